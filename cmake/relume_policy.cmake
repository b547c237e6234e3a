# Compiler policy as INTERFACE targets (not directory-wide flags), linked by every Relume target.
add_library(relume_warnings INTERFACE)
target_compile_options(relume_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wnon-virtual-dtor>
  $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CXX_COMPILER_ID:GNU>>:-Wshadow=local>)

# Fuzzing (docs/architecture.md, "Fuzzing"): libFuzzer binaries for every reader, next to the
# replay tests every build has. Needs clang and the sanitizer build; on by default there.
set(relume_fuzz_default OFF)
if(RELUME_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(relume_fuzz_default ON)
endif()
option(RELUME_FUZZ "Build the libFuzzer targets (clang, with RELUME_SANITIZE)" ${relume_fuzz_default})
if(RELUME_FUZZ AND NOT (RELUME_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang"))
  message(FATAL_ERROR "RELUME_FUZZ needs clang and RELUME_SANITIZE=ON "
                      "(-DCMAKE_CXX_COMPILER=clang++ -DRELUME_SANITIZE=ON)")
endif()

add_library(relume_sanitizers INTERFACE)
if(RELUME_SANITIZE)
  # Line tables are all ASan's and UBSan's reports need (file:line in every frame); full debug
  # info only made the sanitizer build slower to compile and link.
  target_compile_options(relume_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    $<$<CXX_COMPILER_ID:Clang>:-gline-tables-only>)
  target_link_options(relume_sanitizers INTERFACE -fsanitize=address,undefined)
  # Eigen's allocator must be the one Debian's Ceres was compiled with. Eigen switches from
  # glibc's malloc to its own offset-storing aligned malloc when __SANITIZE_ADDRESS__ is defined
  # (gcc, and clang from 15); its allocation functions are inline, so Relume's copies and Ceres'
  # are merged by the linker, and memory that Ceres' BDCSVD allocated one way was freed the
  # other ("attempting free on address which was not malloc()-ed", issue 9). glibc's and ASan's
  # malloc are both 16-byte aligned on x86-64, which is all Eigen needs without AVX.
  target_compile_definitions(relume_sanitizers INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

add_library(relume_policy INTERFACE)
target_link_libraries(relume_policy INTERFACE relume_warnings relume_sanitizers)
