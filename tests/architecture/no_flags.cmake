cmake_minimum_required(VERSION 3.25)
# The library names fields, never the CLI's flags (docs/architecture.md, "Errors"): an InputError
# raised in src/ or include/ whose arguments hold a string literal with "--word" fails here, and so
# does any other such literal on a line that is not a comment. Only
# apps/ maps fields to flags. Run by ctest (architecture_no_flags):
#   cmake -DSOURCE_DIR=<repo> -P no_flags.cmake
# The check reads each `InputError(` up to the `;` that ends its statement; a message built into
# a variable first escapes it, which the review must catch.
file(GLOB_RECURSE files ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.hpp ${SOURCE_DIR}/include/*.hpp)
set(failures "")
foreach(f IN LISTS files)
  file(READ ${f} text)
  # CMake lists split at ';' (and '[' ']' group): make them plain characters first.
  string(REPLACE ";" "<semicolon>" text "${text}")
  string(REPLACE "[" "<lb>" text "${text}")
  string(REPLACE "]" "<rb>" text "${text}")
  set(rest "${text}")
  while(TRUE)
    string(FIND "${rest}" "InputError(" at)
    if(at EQUAL -1)
      break()
    endif()
    string(SUBSTRING "${rest}" ${at} -1 rest)
    string(FIND "${rest}" "<semicolon>" end)
    if(end EQUAL -1)
      set(end 400)
    endif()
    string(SUBSTRING "${rest}" 0 ${end} statement)
    if(statement MATCHES "\"[^\"\n]*--[a-z][^\"\n]*\"")
      set(literal "${CMAKE_MATCH_0}")
      string(REPLACE "<lb>" "[" literal "${literal}")
      string(REPLACE "<rb>" "]" literal "${literal}")
      file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
      string(APPEND failures "${rel}: ${literal}\n")
    endif()
    string(SUBSTRING "${rest}" 11 -1 rest)
  endwhile()
endforeach()
# Any other string literal of the library (status messages, table labels) names no flag either:
# each line that is not a comment.
foreach(f IN LISTS files)
  file(STRINGS ${f} lines)
  set(n 0)
  foreach(line IN LISTS lines)
    math(EXPR n "${n} + 1")
    if(line MATCHES "^[ \t]*//")
      continue()
    endif()
    if(line MATCHES "\"[^\"]*--[a-z][^\"]*\"")
      file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
      string(APPEND failures "${rel}:${n}: ${CMAKE_MATCH_0}\n")
    endif()
  endforeach()
endforeach()
if(failures)
  message(FATAL_ERROR "Library strings that name CLI flags (name the field or option; apps/ maps it to "
                      "the flag):\n${failures}")
endif()
