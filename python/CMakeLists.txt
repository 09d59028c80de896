# `import p4pcal`: the pybind11 module (p4pcal_module.cc), built when pybind11 and the Python
# development files are found; its pytest suite runs under ctest.
#
# Debian's interpreter by default: python3-numpy, python3-pybind11 and python3-opencv are packaged
# for it, while a python3 first on PATH (pyenv, a virtualenv) may have none of them. Set
# Python_EXECUTABLE to build for another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "pybind11 or Python's development files not found: the Python module is not built")
  return()
endif()

# NO_EXTRAS: no link-time optimisation (it tripled the build time for no measurable gain: the
# work is in libp4pcal).
pybind11_add_module(p4pcal_python NO_EXTRAS p4pcal_module.cc)
set(P4PCAL_PYTHON_INTERPRETER ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")
set_target_properties(p4pcal_python PROPERTIES
  OUTPUT_NAME p4pcal
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(p4pcal_python PRIVATE p4pcal ${OpenCV_LIBS})
target_compile_options(p4pcal_python PRIVATE ${P4PCAL_WARNINGS})
# Debian's directory for modules of every Python 3 (relative to the prefix: /usr/lib/python3/
# dist-packages in the package).
set(P4PCAL_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "where the Python module is installed, relative to the prefix")
install(TARGETS p4pcal_python LIBRARY DESTINATION ${P4PCAL_PYTHON_INSTALL_DIR})

if(P4PCAL_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE P4PCAL_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(P4PCAL_PYTEST_MISSING)
    message(WARNING "python3-pytest or python3-numpy missing: the Python tests are not run "
                    "(scripts/install-deps.sh installs them)")
    return()
  endif()
  file(GLOB P4PCAL_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${P4PCAL_PYTHON_TESTS})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python.${test_name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python.${test_name} PROPERTIES
      TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;P4PCAL_BINARY=$<TARGET_FILE:p4pcal_cli>;P4PCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
