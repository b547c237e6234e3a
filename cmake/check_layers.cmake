# The include direction of Relume's layers and domains (docs/architecture.md, "Layers"), checked
# on every build:
#   cmake -DROOT=<source folder> [-DSTAMP=<file to touch>] -P cmake/check_layers.cmake
# Each folder below may include headers of its own folder and of the folders before it in
# RELUME_LAYERS, never of one after it (reconstruct/probe may include reconstruct/io, not
# reconstruct/model; render/ may include reconstruct/, not ui/). Fails naming the file, the line
# and the include.
set(RELUME_LAYERS
  reconstruct/base
  reconstruct/io
  reconstruct/probe
  reconstruct/model
  reconstruct/radiometry
  reconstruct/scene
  render
  ui
  app)

if(NOT ROOT)
  message(FATAL_ERROR "check_layers.cmake: pass -DROOT=<source folder>")
endif()

# The rank of the layer a path (relative to ROOT) belongs to, or -1: the longest prefix wins.
function(relume_layer_rank path out)
  set(best -1)
  set(best_length 0)
  set(rank 0)
  foreach(layer ${RELUME_LAYERS})
    string(LENGTH "${layer}/" length)
    string(SUBSTRING "${path}" 0 ${length} head)
    if(head STREQUAL "${layer}/" AND length GREATER best_length)
      set(best ${rank})
      set(best_length ${length})
    endif()
    math(EXPR rank "${rank} + 1")
  endforeach()
  set(${out} ${best} PARENT_SCOPE)
endfunction()

set(violations "")
set(rank 0)
foreach(layer ${RELUME_LAYERS})
  file(GLOB_RECURSE files RELATIVE ${ROOT} ${ROOT}/${layer}/*.h ${ROOT}/${layer}/*.cpp)
  foreach(file ${files})
    relume_layer_rank("${file}" own)
    if(NOT own EQUAL rank)
      continue()  # belongs to a deeper layer listed separately (reconstruct/base in reconstruct)
    endif()
    file(STRINGS ${ROOT}/${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
    foreach(line ${lines})
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*" "\\1" included "${line}")
      relume_layer_rank("${included}" theirs)
      if(theirs GREATER own)
        list(GET RELUME_LAYERS ${theirs} above)
        string(APPEND violations "\n  ${file}: #include \"${included}\" (${layer} must not "
                                 "include ${above}, a layer above it)")
      endif()
    endforeach()
  endforeach()
  math(EXPR rank "${rank} + 1")
endforeach()

if(violations)
  message(FATAL_ERROR "layer check failed:${violations}\n"
                      "Move the code down, or the dependency up (docs/architecture.md, \"Layers\").")
endif()
if(STAMP)
  file(TOUCH ${STAMP})
endif()
