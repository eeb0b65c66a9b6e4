# Warnings on for every flyloc target; -Werror in CI-like builds would be too brittle across
# compilers, so warnings are kept at zero by review instead.
function(flyloc_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
endfunction()
