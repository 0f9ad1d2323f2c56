# cmake -P script: installs the project into one prefix and moves it to another, then checks the
# installed tree as a user would see it: headers only (no *.in), a consumer that sets no C++
# standard builds with find_package(knotmark) and runs, and the installed knotmark marks a model
# with --mode reexport (which loads the XDE module, found relative to the program).
# The moved prefix lies outside the build tree, whose programs load the build tree's module.
file(REMOVE_RECURSE ${WORK_DIR})
set(temp $ENV{TMPDIR})
if(NOT temp)
  set(temp /tmp)
endif()
string(MD5 build_hash ${BUILD_DIR})
set(installed ${temp}/knotmark-install-test-${build_hash}-installed)
set(prefix ${temp}/knotmark-install-test-${build_hash})
file(REMOVE_RECURSE ${installed} ${prefix})
# The module must be found from the installed tree, not named by the environment.
unset(ENV{KNOTMARK_XDE_MODULE})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    file(REMOVE_RECURSE ${prefix})
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${installed})
file(RENAME ${installed} ${prefix})

file(GLOB_RECURSE templates ${prefix}/include/*.in)
if(templates)
  message(FATAL_ERROR "templates installed with the headers: ${templates}")
endif()

run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j 2)
run(${WORK_DIR}/build/consumer)

set(knotmark ${prefix}/bin/knotmark)
run(${SAMPLE_MODEL} ${WORK_DIR}/model.step)
run(${knotmark} keygen -o ${WORK_DIR}/test.key)
run(${knotmark} embed ${WORK_DIR}/model.step -o ${WORK_DIR}/marked.step --key ${WORK_DIR}/test.key
    --message xde-from-moved-prefix --mode reexport)
execute_process(COMMAND ${knotmark} extract ${WORK_DIR}/marked.step --original ${WORK_DIR}/model.step
                        --key ${WORK_DIR}/test.key
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "xde-from-moved-prefix")
  message(FATAL_ERROR "the re-exported model does not give its message back (${rc}):\n${out}\n${err}")
endif()

# Every library the exported targets link is a target or a path: no bare name (`fec`), no empty
# `$<LINK_ONLY:>` left by a build-only dependency.
file(GLOB targets_files ${prefix}/lib*/cmake/knotmark/knotmarkTargets.cmake)
file(READ ${targets_files} targets)
if(targets MATCHES "LINK_ONLY:>" OR targets MATCHES "[\";]fec[\";]" OR targets MATCHES "LINK_ONLY:fec>")
  message(FATAL_ERROR "the exported link interface names a library by bare name or is empty:\n${targets}")
endif()
file(REMOVE_RECURSE ${prefix})
