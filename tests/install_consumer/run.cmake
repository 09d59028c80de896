# SPDX-License-Identifier: Apache-2.0
# Installs p4pcal into a temporary root and builds the consumer project in this folder against
# it, twice: with find_package(p4pcal CONFIG) and with pkg-config (as a Makefile would). MODE:
#   install  `cmake --install` into WORK_DIR/prefix
#   package  the two Debian packages (cpack -G DEB: p4pcal and libp4pcal-dev), checked with lintian
#            (LINTIAN, when found: no error), unpacked with `dpkg -x` into WORK_DIR/root; then also
#            their dependencies and contents, the packaged tool's --version, man pages, docs and
#            example set, the README's package example and its Python example, and the import.
# A sanitized build passes CONSUMER_LINK_FLAGS so the consumer links the sanitizer runtimes.
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

if(MODE STREQUAL "package")
  run(${CPACK} -G DEB -B ${WORK_DIR}/package --config ${BINARY_DIR}/CPackConfig.cmake)
  file(GLOB runtime_deb ${WORK_DIR}/package/p4pcal_*.deb)
  file(GLOB dev_deb ${WORK_DIR}/package/libp4pcal-dev_*.deb)
  list(LENGTH runtime_deb n_runtime)
  list(LENGTH dev_deb n_dev)
  if(NOT n_runtime EQUAL 1 OR NOT n_dev EQUAL 1)
    message(FATAL_ERROR "expected p4pcal_*.deb and libp4pcal-dev_*.deb in ${WORK_DIR}/package: ${runtime_deb} ${dev_deb}")
  endif()
  # The tool's package depends on runtime libraries only; the -dev package on the -dev packages and p4pcal.
  run(dpkg-deb --field ${runtime_deb} Depends)
  message(STATUS "p4pcal Depends: ${out}")
  # The module's own CPython (issue 30: any python3 was accepted, whose ABI may not be the module's).
  foreach(needed libopencv-core libyaml-cpp python3-numpy libc6 "python3 \\(>= 3\\.[0-9]+~\\), python3 \\(<< 3\\.[0-9]+\\)")
    if(NOT out MATCHES "${needed}")
      message(FATAL_ERROR "p4pcal does not depend on ${needed}: ${out}")
    endif()
  endforeach()
  if(out MATCHES "-dev")
    message(FATAL_ERROR "p4pcal depends on a -dev package: ${out}")
  endif()
  # BLAS by its virtual name, not the building machine's implementation (issue 30: libatlas3-base).
  if(NOT out MATCHES "libblas3 \\| libblas\\.so\\.3" OR out MATCHES "atlas|openblas|blis")
    message(FATAL_ERROR "p4pcal's BLAS dependency is not libblas3 | libblas.so.3: ${out}")
  endif()
  run(dpkg-deb --field ${dev_deb} Depends)
  message(STATUS "libp4pcal-dev Depends: ${out}")
  foreach(needed "p4pcal \\(= ${VERSION}\\)" libceres-dev libopencv-dev libeigen3-dev)
    if(NOT out MATCHES "${needed}")
      message(FATAL_ERROR "libp4pcal-dev does not depend on ${needed}: ${out}")
    endif()
  endforeach()
  run(dpkg-deb --contents ${runtime_deb})
  if(out MATCHES "usr/include|\\.a\n")
    message(FATAL_ERROR "p4pcal holds development files:\n${out}")
  endif()
  # Debian's own check: no error (warnings are printed).
  if(LINTIAN)
    foreach(deb ${runtime_deb} ${dev_deb})
      execute_process(COMMAND ${LINTIAN} --fail-on error --allow-root ${deb}
                      RESULT_VARIABLE rc OUTPUT_VARIABLE lint ERROR_VARIABLE lint_err)
      message(STATUS "lintian ${deb}:\n${lint}")
      if(NOT rc EQUAL 0)
        message(FATAL_ERROR "lintian reports errors on ${deb} (${rc}):\n${lint}${lint_err}")
      endif()
    endforeach()
  endif()
  run(dpkg -x ${runtime_deb} ${WORK_DIR}/root)
  run(dpkg -x ${dev_deb} ${WORK_DIR}/root)
  set(prefix ${WORK_DIR}/root/usr)
else()
  run(${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${WORK_DIR}/prefix)
  set(prefix ${WORK_DIR}/prefix)
endif()

file(GLOB_RECURSE pc_files ${prefix}/*/p4pcal.pc)
# The library, its CMake package and p4pcal.pc under the multiarch directory (LIBDIR, e.g.
# lib/x86_64-linux-gnu: issue 30 found the .pc under lib/pkgconfig).
foreach(path include/p4pcal/analysis/budget.h include/p4pcal/base/version.h bin/p4pcal ${LIBDIR}/cmake/p4pcal/p4pcalConfig.cmake
             ${LIBDIR}/cmake/p4pcal/FindLibdeflate.cmake ${LIBDIR}/libp4pcal.a ${LIBDIR}/pkgconfig/p4pcal.pc
             ${LIBDIR}/cmake/p4pcal/p4pcalConfigVersion.cmake share/bash-completion/completions/p4pcal)
  if(NOT EXISTS ${prefix}/${path})
    message(FATAL_ERROR "not installed: ${path}")
  endif()
endforeach()
if(NOT pc_files)
  message(FATAL_ERROR "not installed: p4pcal.pc")
endif()

# find_package(p4pcal CONFIG)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install_consumer/project -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release -DP4PCAL_EXPECTED_VERSION=${VERSION}
    "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_LINK_FLAGS}")
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
message(STATUS "CMake consumer: ${out}")

# pkg-config, as a Makefile would use it: c++ $(pkg-config --cflags p4pcal) ... $(pkg-config --static
# --libs p4pcal) (a static library: what it links is private). Not all of OpenCV: only its modules.
get_filename_component(pc_dir ${pc_files} DIRECTORY)
set(ENV{PKG_CONFIG_PATH} ${pc_dir})
run(pkg-config --modversion p4pcal)
string(STRIP "${out}" pc_version)
if(NOT pc_version STREQUAL VERSION)
  message(FATAL_ERROR "pkg-config says p4pcal ${pc_version}, the build is ${VERSION}")
endif()
run(pkg-config --libs p4pcal)
if(NOT out MATCHES "^-L[^ ]+ -lp4pcal *\n$")
  message(FATAL_ERROR "pkg-config --libs p4pcal (shared use) should be -L... -lp4pcal only: ${out}")
endif()
run(pkg-config --cflags --static --libs p4pcal)
string(REGEX MATCHALL "-lopencv_[a-z0-9]+" opencv_libs "${out}")
list(REMOVE_DUPLICATES opencv_libs)
list(LENGTH opencv_libs n_opencv)
if(n_opencv GREATER 8)
  message(FATAL_ERROR "pkg-config --static --libs p4pcal links ${n_opencv} OpenCV libraries: ${out}")
endif()
separate_arguments(pc_flags UNIX_COMMAND "${out}")
separate_arguments(link_flags UNIX_COMMAND "${CONSUMER_LINK_FLAGS}")
run(${CXX} -std=c++17 -O1 ${SOURCE_DIR}/tests/install_consumer/project/main.cc -o ${WORK_DIR}/consumer_pc
    ${pc_flags} ${link_flags})
run(${WORK_DIR}/consumer_pc)
message(STATUS "pkg-config consumer: ${out}")

# Every C++ snippet of the README compiles and links as written (its #include lines at the top,
# the rest in main) against the installed library: issue 30's example did not (SeedDesign needs
# formats/design_file.h). The text is searched, not split into a CMake list: code holds ';'.
file(READ ${SOURCE_DIR}/README.md readme_text)
set(snippets 0)
foreach(attempt RANGE 100)  # (a script without a policy version has no while(TRUE))
  string(FIND "${readme_text}" "```cpp\n" start)
  if(start EQUAL -1)
    break()
  endif()
  math(EXPR start "${start} + 7")
  string(SUBSTRING "${readme_text}" ${start} -1 readme_text)
  string(FIND "${readme_text}" "```" end)
  string(SUBSTRING "${readme_text}" 0 ${end} code)
  string(SUBSTRING "${readme_text}" ${end} -1 readme_text)
  string(REGEX MATCHALL "#include [^\n]*" includes "${code}")
  string(REPLACE ";" "\n" includes "${includes}")
  string(REGEX REPLACE "#include [^\n]*\n" "" body "${code}")
  math(EXPR snippets "${snippets} + 1")
  file(WRITE ${WORK_DIR}/readme_snippet_${snippets}.cc "${includes}\nint main() {\n${body}  return 0;\n}\n")
  run(${CXX} -std=c++17 -O0 ${WORK_DIR}/readme_snippet_${snippets}.cc -o ${WORK_DIR}/readme_snippet_${snippets}
      ${pc_flags} ${link_flags})
endforeach()
if(snippets EQUAL 0)
  message(FATAL_ERROR "README.md has no C++ snippet")
endif()
message(STATUS "the README's ${snippets} C++ snippets compile and link")

if(MODE STREQUAL "package")
  run(${prefix}/bin/p4pcal --version)
  if(NOT out STREQUAL "p4pcal ${VERSION}\n")
    message(FATAL_ERROR "packaged p4pcal --version: ${out}")
  endif()
  foreach(path share/man/man1/p4pcal.1.gz share/man/man1/p4pcal-pose.1.gz share/man/man1/p4pcal-calibrate.1.gz
               share/doc/p4pcal/copyright share/doc/p4pcal/changelog.gz share/doc/p4pcal/README.md
               share/doc/p4pcal/docs/conventions.md share/doc/libp4pcal-dev/copyright
               share/p4pcal/data/opencv-chessboard-9x6-left/left01.jpg share/p4pcal/zhu2018_table1.yaml)
    if(NOT EXISTS ${prefix}/${path})
      message(FATAL_ERROR "not in the packages: ${path}")
    endif()
  endforeach()
  run(gzip -dc ${prefix}/share/man/man1/p4pcal.1.gz)
  if(NOT out MATCHES "\n\\.SH EXAMPLES\n")
    message(FATAL_ERROR "man p4pcal has no EXAMPLES section")
  endif()
  # The README's examples from the installed package and its example set (README: "From the
  # package"): the shell block with the package's tool first on PATH, then the Python block in
  # /usr/share/p4pcal with the package's module.
  file(READ ${SOURCE_DIR}/README.md readme)
  string(REGEX MATCH "<!-- package example -->\n```sh\n([^`]*)```" block "${readme}")
  if(NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "README.md has no package example block")
  endif()
  string(REPLACE "/usr/share/p4pcal" "${prefix}/share/p4pcal" commands "${CMAKE_MATCH_1}")
  # Debian's interpreter as `python3` (the one the module is built for; a pyenv shim may come first).
  set(ENV{PATH} "${prefix}/bin:/usr/bin:$ENV{PATH}")
  set(ENV{TMPDIR} ${WORK_DIR})
  if(PYTHON)
    set(ENV{PYTHONPATH} ${prefix}/lib/python3/dist-packages)
  endif()
  file(WRITE ${WORK_DIR}/package_example.sh "${commands}")  # a file: CMake would split at each ';'
  run(bash -euo pipefail ${WORK_DIR}/package_example.sh)
  message(STATUS "the README's package example:\n${out}")
  if(PYTHON)
    string(REGEX MATCH "```python\n([^`]*)```" block "${readme}")
    file(WRITE ${WORK_DIR}/readme_example.py "${CMAKE_MATCH_1}")
    run(${CMAKE_COMMAND} -E chdir ${prefix}/share/p4pcal ${PYTHON} ${WORK_DIR}/readme_example.py)
    message(STATUS "the README's Python example from the package:\n${out}")
  endif()
  if(PYTHON)
    set(ENV{PYTHONPATH} ${prefix}/lib/python3/dist-packages)
    # (no semicolon: it would split the argument in CMake)
    run(${PYTHON} -c "print(__import__('p4pcal').__version__, __import__('p4pcal').__file__)")
    if(NOT out MATCHES "^${VERSION} ${prefix}/lib/python3/dist-packages/p4pcal")
      message(FATAL_ERROR "the packaged Python module: ${out}")
    endif()
    message(STATUS "Python: ${out}")
  endif()
endif()
