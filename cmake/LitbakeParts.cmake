# The optional parts of a litbake build and the table of them that configure
# prints and writes to <build>/litbake-parts.txt (scripts/install-deps.sh
# check reads it: `make test` fails where a part is off for want of packages
# that are installed).
#
# A part with an option (LITBAKE_BUILD_PYTHON, LITBAKE_WITH_OPENMESH,
# LITBAKE_WITH_OSMESA) takes one of
#   AUTO  the default: built where its packages are found, decided afresh at
#         every configure (nothing about the packages is kept in the cache);
#   ON    required: configure fails without its packages;
#   OFF   not built.
# The other parts (the viewer checks, the fuzz replay) come with the tests
# wherever their programs are found.

# litbake_auto_option(NAME DOC): declares the AUTO / ON / OFF option NAME and
# writes its value back to the cache in that spelling (any CMake boolean is
# accepted: yes, true, 1 and the like).
function(litbake_auto_option name doc)
  set(${name} AUTO CACHE STRING "${doc} (AUTO: where found; ON: required; OFF)")
  set_property(CACHE ${name} PROPERTY STRINGS AUTO ON OFF)
  string(TOUPPER "${${name}}" value)
  if(value STREQUAL "AUTO")
    return()
  elseif(value MATCHES "^(ON|YES|Y|TRUE|1)$")
    set(value ON)
  elseif(value MATCHES "^(OFF|NO|N|FALSE|0|)$")
    set(value OFF)
  else()
    message(FATAL_ERROR "${name} is '${${name}}': use AUTO, ON or OFF")
  endif()
  set_property(CACHE ${name} PROPERTY VALUE ${value})
endfunction()

# litbake_part(NAME STATE KIND DETAIL): records part NAME for the table.
#   STATE  ON or OFF
#   KIND   built    (ON: DETAIL says what it was built with)
#          missing  (OFF: AUTO did not find its packages; DETAIL names them)
#          off      (OFF: an option or the kind of build leaves it out; DETAIL says which)
function(litbake_part name state kind detail)
  if(NOT state MATCHES "^(ON|OFF)$" OR NOT kind MATCHES "^(built|missing|off)$")
    message(FATAL_ERROR "litbake_part(${name}): state '${state}', kind '${kind}'")
  endif()
  set_property(GLOBAL APPEND PROPERTY LITBAKE_PARTS "${name}\t${state}\t${kind}\t${detail}")
endfunction()

# litbake_missing(OUT NAME DEBIAN [NAME DEBIAN...]): "not found: NAME
# (DEBIAN), ..." for a part's DETAIL, each NAME that
# CMAKE_DISABLE_FIND_PACKAGE_<NAME> hides said to be hidden instead.
function(litbake_missing out)
  list(LENGTH ARGN count)
  math(EXPR odd "${count} % 2")
  if(count EQUAL 0 OR odd)
    message(FATAL_ERROR "litbake_missing(${out} ${ARGN}): NAME DEBIAN pairs expected")
  endif()
  set(items)
  while(count GREATER 0)
    list(POP_FRONT ARGN name package)
    math(EXPR count "${count} - 2")
    if(CMAKE_DISABLE_FIND_PACKAGE_${name})
      list(APPEND items "${name} (hidden by CMAKE_DISABLE_FIND_PACKAGE_${name})")
    else()
      list(APPEND items "${name} (${package})")
    endif()
  endwhile()
  list(JOIN items ", " text)
  set(${out} "not found: ${text}" PARENT_SCOPE)
endfunction()

# litbake_write_parts(NAME...): prints the table of the parts NAME... in that
# order (each recorded once) and writes litbake-parts.txt, one part a line:
# NAME<TAB>STATE<TAB>KIND<TAB>DETAIL.
function(litbake_write_parts)
  get_property(parts GLOBAL PROPERTY LITBAKE_PARTS)
  list(LENGTH parts recorded)
  list(LENGTH ARGN wanted)
  if(NOT recorded EQUAL wanted)
    message(FATAL_ERROR "litbake parts: ${recorded} recorded, ${wanted} named (${ARGN})")
  endif()
  set(file_text "")
  set(summary "")
  message(STATUS "litbake parts (${PROJECT_BINARY_DIR}/litbake-parts.txt):")
  foreach(name IN LISTS ARGN)
    set(found ${parts})
    list(FILTER found INCLUDE REGEX "^${name}\t")
    list(LENGTH found count)
    if(NOT count EQUAL 1)
      message(FATAL_ERROR "litbake parts: ${name} recorded ${count} times")
    endif()
    string(REPLACE "\t" ";" fields "${found}")
    list(GET fields 1 state)
    list(GET fields 3 detail)
    string(APPEND file_text "${found}\n")
    string(APPEND summary " ${name} ${state}")
    string(LENGTH "${name}" length)
    math(EXPR pad "13 - ${length}")
    string(REPEAT " " ${pad} spaces)
    if(state STREQUAL "ON")
      string(APPEND state " ")
    endif()
    message(STATUS "  ${name}${spaces}${state}  ${detail}")
  endforeach()
  message(STATUS "litbake parts:${summary}")
  file(WRITE ${PROJECT_BINARY_DIR}/litbake-parts.txt "${file_text}")
endfunction()
