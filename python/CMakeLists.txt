# The `litbake` Python module (pybind11, python/litbake_module.cpp) and its
# pytest suite (python/tests). Built with Debian's /usr/bin/python3, the
# interpreter python3-numpy, python3-pybind11 and python3-pytest install into
# (a pyenv or venv python3 earlier on PATH usually lacks them); pass
# -DPython3_EXECUTABLE=... to build for another interpreter.
litbake_auto_option(LITBAKE_BUILD_PYTHON "Build the litbake Python module (pybind11, NumPy, Python 3 headers)")
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the litbake module is built for and tested with")
endif()

# litbake_python_off(KIND DETAIL): the module is not built; a request for it
# (ON) fails with DETAIL.
function(litbake_python_off kind detail)
  if(LITBAKE_BUILD_PYTHON STREQUAL "ON" AND kind STREQUAL "missing")
    message(FATAL_ERROR "LITBAKE_BUILD_PYTHON is ON but ${detail}; install them (scripts/install-deps.sh) "
                        "or pass -DLITBAKE_BUILD_PYTHON=OFF")
  elseif(LITBAKE_BUILD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "LITBAKE_BUILD_PYTHON is ON but ${detail}")
  endif()
  litbake_part(python OFF ${kind} "${detail}")
endfunction()

if(LITBAKE_BUILD_PYTHON STREQUAL "OFF")
  litbake_part(python OFF off "LITBAKE_BUILD_PYTHON=OFF")
  return()
endif()
if(NOT TARGET litbake_extras)
  litbake_python_off(off "LITBAKE_BUILD_EXTRAS=OFF (the module has render and image functions)")
  return()
endif()
# AUTO leaves the module out of sanitizer and fuzzing builds: a module built
# with -fsanitize loads into Python only with the sanitizer runtime preloaded.
if(LITBAKE_BUILD_PYTHON STREQUAL "AUTO" AND (LITBAKE_SANITIZE OR LITBAKE_FUZZ))
  litbake_part(python OFF off "sanitizer or fuzzing build (LITBAKE_BUILD_PYTHON=ON builds it)")
  return()
endif()

find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
# With Python3 found first, pybind11 uses FindPython's Python3 targets.
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  set(_missing)
  if(CMAKE_DISABLE_FIND_PACKAGE_Python3)
    list(APPEND _missing Python3 python3-dev)
  else()
    if(NOT Python3_Interpreter_FOUND)
      list(APPEND _missing "Python 3 at ${Python3_EXECUTABLE}" python3)
    endif()
    if(NOT Python3_Development.Module_FOUND)
      list(APPEND _missing "Python 3 headers" python3-dev)
    endif()
    if(NOT Python3_NumPy_FOUND)
      list(APPEND _missing NumPy python3-numpy)
    endif()
  endif()
  # pybind11 is looked for once Python 3 is found.
  if(NOT pybind11_FOUND)
    list(APPEND _missing pybind11 pybind11-dev)
  endif()
  litbake_missing(_missing ${_missing})
  litbake_python_off(missing "${_missing}")
  return()
endif()
litbake_part(python ON built
  "${Python3_EXECUTABLE} (Python ${Python3_VERSION}, NumPy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")

# The module file is litbake.<abi>.so in <build>/python, the folder to put on PYTHONPATH.
# NO_EXTRAS: no LTO or stripping (the work is in the static libraries, built without LTO).
pybind11_add_module(litbake_python NO_EXTRAS litbake_module.cpp bake_keywords.cpp)
set_target_properties(litbake_python PROPERTIES
  OUTPUT_NAME litbake
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(litbake_python PRIVATE litbake litbake_extras litbake_internal litbake_warnings)

# bench/bench_python.py's C++ side: bake_mesh timed in the benchmark's own process.
if(LITBAKE_BUILD_BENCH)
  pybind11_add_module(litbake_bench_api NO_EXTRAS ${PROJECT_SOURCE_DIR}/bench/cpp_bake_timer.cpp)
  set_target_properties(litbake_bench_api PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(litbake_bench_api PRIVATE litbake litbake_warnings)
endif()

if(LITBAKE_BUILD_TESTS)
  # pytest compares the module with the CLI's files, so it needs the program too.
  add_dependencies(litbake_python litbake_cli)
  add_test(NAME python
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:litbake_python>;LITBAKE_CLI=$<TARGET_FILE:litbake_cli>;LITBAKE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
