# Compiler policy as INTERFACE targets (not directory-wide flags), linked by every Relume target.
add_library(relume_warnings INTERFACE)
target_compile_options(relume_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor>)

add_library(relume_sanitizers INTERFACE)
if(RELUME_SANITIZE)
  target_compile_options(relume_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(relume_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

add_library(relume_policy INTERFACE)
target_link_libraries(relume_policy INTERFACE relume_warnings relume_sanitizers)
