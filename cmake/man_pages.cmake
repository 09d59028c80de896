# SPDX-License-Identifier: Apache-2.0
# Writes the man pages, one per command, from the tool's own --help and --version texts with
# help2man: p4pcal.1 and p4pcal-<command>.1 for each line of `p4pcal --commands` ("name<TAB>
# summary"). Run at build time:
#   cmake -DTOOL=path/to/p4pcal -DHELP2MAN=path/to/help2man -DOUTPUT_DIR=dir -DDOC_DIR=/usr/share/doc/p4pcal
#         -P man_pages.cmake
# Each page is written gzipped (p4pcal.1.gz); SEE ALSO names the other pages and DOC_DIR.
file(MAKE_DIRECTORY ${OUTPUT_DIR})
execute_process(COMMAND ${TOOL} --commands OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${TOOL} --commands failed: ${rc}")
endif()
string(REPLACE ";" "," listing "${listing}")
string(REPLACE "\n" ";" lines "${listing}")
set(commands "")
set(see_also "")
foreach(line ${lines})
  string(FIND "${line}" "\t" tab)
  if(tab GREATER 0)
    string(SUBSTRING "${line}" 0 ${tab} command)
    math(EXPR after "${tab} + 1")
    string(SUBSTRING "${line}" ${after} -1 summary)
    list(APPEND commands ${command})
    set(summary_${command} "${summary}")
    string(APPEND see_also ".BR p4pcal-${command} (1),\n")
  endif()
endforeach()
set(include_file ${OUTPUT_DIR}/see_also.h2m)
# EXAMPLES: what the README's package example runs, on the example sets the package ships.
set(examples "[EXAMPLES]\n"
    "The example sets are in /usr/share/p4pcal/data (the Debian package's).\n.PP\n"
    "The first-order error budget of the seed's design (the extended Table 3):\n.IP\np4pcal budget\n.PP\n"
    "Intrinsics and their covariance from a chessboard set, with the verdict:\n.IP\n"
    "p4pcal calibrate \\-\\-target checkerboard:9x6:25 \\-\\-images /usr/share/p4pcal/data/opencv-chessboard-9x6-left \\-\\-output camera.yaml\n.PP\n"
    "Each image's attitude and translation with their uncertainty, the intrinsics' included:\n.IP\n"
    "p4pcal pose \\-\\-camera camera.yaml \\-\\-target checkerboard:9x6:25 \\-\\-images /usr/share/p4pcal/data/opencv-chessboard-9x6-left \\-\\-csv poses.csv\n.PP\n"
    "A ChArUco board's corners as a corners file:\n.IP\n"
    "p4pcal detect \\-\\-target charuco:5x7:40:20:DICT_6X6_250 \\-\\-images /usr/share/p4pcal/data/charuco-5x7-tutorial \\-\\-corners charuco.corners\n.PP\n"
    "Where to hold the board next, and whether two calibrations agree:\n.IP\n"
    "p4pcal next\\-view \\-\\-target checkerboard:9x6:25 \\-\\-images /usr/share/p4pcal/data/opencv-chessboard-9x6-left\n.br\n"
    "p4pcal diff camera.yaml other.yaml\n")
string(REPLACE ";" "" examples "${examples}")
file(WRITE ${include_file} "${examples}[SEE ALSO]\n.BR p4pcal (1),\n${see_also}and the documentation in ${DOC_DIR} (the Debian package's; PREFIX/share/doc/p4pcal when installed elsewhere): README.md and docs/ (conventions.md: frames, angles and covariance order; config.md: the design file; verdict.md; reliability.md).\n")
# One page; a command's page is retitled p4pcal-<command> (help2man names it after the binary).
function(write_page page name)
  set(output ${OUTPUT_DIR}/${page}.1)
  execute_process(COMMAND ${HELP2MAN} --no-info --no-discard-stderr --section=1 --source=p4pcal
                          --include=${include_file} "--name=${name}" --output=${output} ${ARGN} ${TOOL}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "help2man for ${output} failed: ${rc} ${err}")
  endif()
  file(READ ${output} text)
  string(TOUPPER ${page} title)
  string(REGEX REPLACE "\n\\.TH P4PCAL " "\n.TH ${title} " text "${text}")
  string(REGEX REPLACE "\n\\.SH NAME\np4pcal " "\n.SH NAME\n${page} " text "${text}")
  file(WRITE ${output} "${text}")
  # Installed gzipped at the best compression, without name or time (reproducible; Debian policy 12.1).
  execute_process(COMMAND gzip -9nf ${output} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "gzip ${output} failed: ${rc}")
  endif()
endfunction()
write_page(p4pcal "camera attitude and intrinsic calibration from planar targets, with uncertainty")
foreach(command ${commands})
  write_page(p4pcal-${command} "${summary_${command}}"
             "--help-option=${command} --help" "--version-option=${command} --version")
endforeach()
file(REMOVE ${include_file})
