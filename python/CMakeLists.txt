# SPDX-License-Identifier: Apache-2.0
# `import p4pcal`: the pybind11 module (src/module.cc and the sources below), built when pybind11 and the Python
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

# The package p4pcal/: __init__.py (configured with the interpreter the module is built for), the
# type stubs and py.typed beside the compiled p4pcal._p4pcal, in the build tree as installed.
# NO_EXTRAS: no link-time optimisation (it tripled the build time for no measurable gain: the
# work is in libp4pcal).
pybind11_add_module(p4pcal_python NO_EXTRAS
  src/module.cc src/errors.cc src/interrupt.cc src/arguments.cc src/tables.cc
  src/camera.cc src/target.cc src/pose.cc src/detection.cc src/calibration.cc src/calibration_state.cc src/next_view.cc src/design.cc src/rig.cc)
set(P4PCAL_PYTHON_INTERPRETER ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")
# The package's Depends: the module is built for this CPython's ABI (cpython-3XY) alone.
math(EXPR p4pcal_python_next "${Python_VERSION_MINOR} + 1")
set(P4PCAL_PYTHON_DEPENDS
    "python3 (>= ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}~), python3 (<< ${Python_VERSION_MAJOR}.${p4pcal_python_next})"
    CACHE INTERNAL "the Debian dependency on the Python the module is built for")
set(P4PCAL_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/p4pcal)
set_target_properties(p4pcal_python PROPERTIES
  OUTPUT_NAME _p4pcal
  LIBRARY_OUTPUT_DIRECTORY ${P4PCAL_PACKAGE_DIR})
target_link_libraries(p4pcal_python PRIVATE p4pcal ${OpenCV_LIBS})
target_compile_options(p4pcal_python PRIVATE ${P4PCAL_WARNINGS})
# FindPython names CPython "Python"; sys.implementation (the ImportError's other half) says CPython.
string(REPLACE "Python" "CPython" P4PCAL_PYTHON_ID "${Python_INTERPRETER_ID}")
set(P4PCAL_PYTHON_BUILT_FOR "${P4PCAL_PYTHON_ID} ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}")
configure_file(p4pcal/__init__.py.in ${P4PCAL_PACKAGE_DIR}/__init__.py @ONLY)
# The stubs: the template with each options class written from its table by the built module
# (stubgen.py), again whenever the module or the template changes.
add_custom_command(OUTPUT ${P4PCAL_PACKAGE_DIR}/_p4pcal.pyi
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
          ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stubgen.py
          ${CMAKE_CURRENT_SOURCE_DIR}/p4pcal/_p4pcal.pyi.in ${P4PCAL_PACKAGE_DIR}/_p4pcal.pyi
  DEPENDS p4pcal_python ${CMAKE_CURRENT_SOURCE_DIR}/stubgen.py ${CMAKE_CURRENT_SOURCE_DIR}/p4pcal/_p4pcal.pyi.in
  COMMENT "p4pcal/_p4pcal.pyi: the options classes from their tables"
  VERBATIM)
add_custom_target(p4pcal_python_stubs ALL DEPENDS ${P4PCAL_PACKAGE_DIR}/_p4pcal.pyi)
configure_file(p4pcal/py.typed ${P4PCAL_PACKAGE_DIR}/py.typed COPYONLY)
# Debian's directory for modules of every Python 3 (relative to the prefix: /usr/lib/python3/
# dist-packages in the package).
set(P4PCAL_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "where the Python package is installed, relative to the prefix")
install(TARGETS p4pcal_python LIBRARY DESTINATION ${P4PCAL_PYTHON_INSTALL_DIR}/p4pcal COMPONENT runtime)
install(FILES ${P4PCAL_PACKAGE_DIR}/__init__.py ${P4PCAL_PACKAGE_DIR}/_p4pcal.pyi ${P4PCAL_PACKAGE_DIR}/py.typed
        DESTINATION ${P4PCAL_PYTHON_INSTALL_DIR}/p4pcal COMPONENT runtime)

if(P4PCAL_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE P4PCAL_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(P4PCAL_PYTEST_MISSING)
    message(WARNING "python3-pytest or python3-numpy missing: the Python tests are not run "
                    "(scripts/install-deps.sh installs them)")
    return()
  endif()
  file(GLOB P4PCAL_PYTHON_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  foreach(test_file ${P4PCAL_PYTHON_TESTS})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python.${test_name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python.${test_name} PROPERTIES
      TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;P4PCAL_BINARY=$<TARGET_FILE:p4pcal_cli>;P4PCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
