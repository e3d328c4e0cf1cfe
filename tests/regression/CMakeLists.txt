# Whole-program tests: determinism across thread counts, `gavel run ci`, the run file read with
# h5py, resume bitwise, bad input.
add_executable(gavel_determinism_probe DeterminismProbe.cpp)
target_include_directories(gavel_determinism_probe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_determinism_probe PRIVATE gavel::kernels)
gavel_target_options(gavel_determinism_probe KERNELS)
add_test(NAME determinism.threads
         COMMAND ${CMAKE_COMMAND} -DPROBE=$<TARGET_FILE:gavel_determinism_probe>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/determinism.cmake)
# The thread probe runs OpenMP with two threads and claims both cores (see
# tests/unit/CMakeLists.txt); the ci runs below are under 2000 disks and run on Serial.
set_tests_properties(determinism.threads PROPERTIES PROCESSORS 2 ENVIRONMENT "OMP_WAIT_POLICY=passive")

set(_h5py_found FALSE)
if(GAVEL_PYTHON)
  execute_process(COMMAND ${GAVEL_PYTHON} -c "import h5py, numpy" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(_h5py_found TRUE)
  endif()
endif()
if(NOT _h5py_found)
  message(WARNING "gavel: no Python with h5py and numpy; the run-file tests are not registered "
                  "(install python3-h5py)")
  return()
endif()

set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${_work})
# `gavel run ci`: at least 20 avalanches, energy residual below 1e-3 of the input work and
# sigma_x error below 1e-3 while driving; then the file read with h5py against the run-file schema
# (generated/run_file_schema.json, the tables of docs/format.md), and
# /sample against the disks and the configuration (ci, compacted without friction, misses its
# porosity 0.17 and must say so)
add_test(NAME run.ci COMMAND gavel run ci --out ${_work}/ci.h5 --overwrite --quiet)
set_tests_properties(run.ci PROPERTIES FIXTURES_SETUP ci_run TIMEOUT 600)
add_test(NAME run.ci.h5py
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_run_file.py ${_work}/ci.h5
                 --schema ${GAVEL_RUN_FILE_SCHEMA}
                 --min-avalanches 20 --max-residual 1e-3 --max-servo-error 1e-3
                 --gavel $<TARGET_FILE:gavel> --expect-porosity-warning yes)
set_tests_properties(run.ci.h5py PROPERTIES FIXTURES_REQUIRED ci_run)
# `gavel run ci` to eps_y = 1e-3 (5 avalanches) with the launches per step and with the resident
# step (one launch per batch, kernels/ResidentStep.hpp): bitwise the same catalog and time series
# (tests/regression/same_catalog.py)
foreach(_kernel launches resident)
  add_test(NAME run.step_kernel.${_kernel}
           COMMAND gavel run ci --until-strain 0.001 --set run.step_kernel=${_kernel}
                   --out ${_work}/ci-${_kernel}.h5 --overwrite --quiet)
  set_tests_properties(run.step_kernel.${_kernel} PROPERTIES FIXTURES_SETUP step_kernel_runs TIMEOUT 300)
endforeach()
add_test(NAME run.step_kernel.same
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/same_catalog.py ${_work}/ci-launches.h5
                 ${_work}/ci-resident.h5)
set_tests_properties(run.step_kernel.same PROPERTIES FIXTURES_REQUIRED step_kernel_runs)
# tests/regression/same_trajectory.py, which checks a run continued on another card or backend
# against a run of the same seed over the steps they share: the run to eps_y = 1e-3 is the start
# of the full ci run (bitwise, --rtol 0); a run of another seed is told apart by its sample
add_test(NAME run.same_trajectory.prefix
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/same_trajectory.py ${_work}/ci.h5
                 ${_work}/ci-resident.h5 --rtol 0)
set_tests_properties(run.same_trajectory.prefix PROPERTIES FIXTURES_REQUIRED "ci_run;step_kernel_runs")
add_test(NAME run.same_trajectory.seed2
         COMMAND gavel run ci --until-strain 0.0005 --set run.seed=2 --out ${_work}/ci-seed2.h5
                 --overwrite --quiet)
set_tests_properties(run.same_trajectory.seed2 PROPERTIES FIXTURES_SETUP ci_seed2 TIMEOUT 300)
add_test(NAME run.same_trajectory.other_seed
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/same_trajectory.py ${_work}/ci.h5
                 ${_work}/ci-seed2.h5)
set_tests_properties(run.same_trajectory.other_seed PROPERTIES FIXTURES_REQUIRED "ci_run;ci_seed2"
                     PASS_REGULAR_EXPRESSION "/sample/position0 is not bitwise the same")
# a run file of format_version 1 committed as written (tests/data/): a later gavel still describes,
# analyses, exports and resumes it
add_test(NAME run.old_format
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/old_format_test.py $<TARGET_FILE:gavel>
                 ${PROJECT_SOURCE_DIR}/tests/data/run-format1-ci40.h5 ${_work}/old_format)
# With OpenMP built, a run started on Serial is also resumed on OpenMP: moving a run to another
# backend keeps its bits.
set(_resume_other "")
if("OPENMP" IN_LIST GAVEL_BACKENDS)
  set(_resume_other --other-backend openmp)
endif()
add_test(NAME run.resume_bitwise
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.py $<TARGET_FILE:gavel> ${_work}/resume
                 ${_resume_other})
set_tests_properties(run.resume_bitwise PROPERTIES TIMEOUT 900)
add_test(NAME run.wall_time
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/wall_time_test.py $<TARGET_FILE:gavel> ${_work}/wall_time)
set_tests_properties(run.wall_time PROPERTIES TIMEOUT 900)
# a single run on the resident step on OpenMP of two threads says that it uses one of them
if("OPENMP" IN_LIST GAVEL_BACKENDS)
  add_test(NAME run.step_kernel_warning
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/step_kernel_warning_test.py
                   $<TARGET_FILE:gavel> ${_work}/step_kernel_warning)
  set_tests_properties(run.step_kernel_warning PROPERTIES TIMEOUT 600 PROCESSORS 2)
endif()
add_test(NAME reproduce.driver
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.py $<TARGET_FILE:gavel> ${_work}/reproduce)
set_tests_properties(reproduce.driver PROPERTIES TIMEOUT 900)
# The committed reproduction is what its reduced files give: checksums against the manifest, the
# analyses, tables.md and exponents.txt made again, docs/reproduction.md's rows against tables.md.
add_test(NAME reproduce.committed_files
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reproduction_files_test.py $<TARGET_FILE:gavel>
                 ${PROJECT_SOURCE_DIR}/docs/reproduction ${PROJECT_SOURCE_DIR}/docs/reproduction.md
                 ${_work}/reproduction_files)
set_tests_properties(reproduce.committed_files PROPERTIES TIMEOUT 300)
# Progress lines in a log (stderr a pipe), then the time series' sampling while relaxing and the
# columns' compression against a second run (tests/regression/output_test.py).
add_test(NAME run.progress_piped
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/output_test.py $<TARGET_FILE:gavel> ${_work}/output progress)
set_tests_properties(run.progress_piped PROPERTIES FIXTURES_SETUP output_run TIMEOUT 300)
add_test(NAME run.relaxation_sampling
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/output_test.py $<TARGET_FILE:gavel> ${_work}/output sampling)
set_tests_properties(run.relaxation_sampling PROPERTIES FIXTURES_REQUIRED output_run TIMEOUT 300)
# Ensembles (gavel run --seeds/--replicas, app/Ensemble.hpp): each sample's file is the single
# run's; SIGTERM reaches the running samples; a second process is refused (ensemble.lock);
# killed, resumed and finished equals straight; a failing sample does not stop the others.
# run.ensemble.input: the bad input and a two-sample ensemble only (for the instrumented build).
add_test(NAME run.ensemble
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ensemble_test.py $<TARGET_FILE:gavel> ${_work}/ensemble)
set_tests_properties(run.ensemble PROPERTIES TIMEOUT 900)
add_test(NAME run.ensemble.input
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ensemble_test.py $<TARGET_FILE:gavel> ${_work}/ensemble-input --quick)
set_tests_properties(run.ensemble.input PROPERTIES TIMEOUT 900)
add_test(NAME run.bad_input
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py $<TARGET_FILE:gavel> ${_work}/bad_input)

# With a device backend: `gavel run ci` on the host (Serial, bitwise the OpenMP result) and on the
# device; their catalogs agree in event count and mean energy drop within sampling errors.
if("CUDA" IN_LIST GAVEL_BACKENDS)
  add_test(NAME run.ci.serial COMMAND gavel run ci --set run.backend=serial --out ${_work}/ci-serial.h5 --overwrite --quiet)
  add_test(NAME run.ci.cuda COMMAND gavel run ci --set run.backend=cuda --out ${_work}/ci-cuda.h5 --overwrite --quiet)
  set_tests_properties(run.ci.serial PROPERTIES FIXTURES_SETUP ci_backends TIMEOUT 600)
  set_tests_properties(run.ci.cuda PROPERTIES FIXTURES_SETUP ci_backends TIMEOUT 600)
  add_test(NAME run.ci.backends
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare_catalogs.py ${_work}/ci-serial.h5 ${_work}/ci-cuda.h5)
  set_tests_properties(run.ci.backends PROPERTIES FIXTURES_REQUIRED ci_backends)
endif()

# `gavel export --format lammps-data` and its input deck replayed in LAMMPS (Debian's lmp,
# installed by scripts/install-system-deps.sh --with-tests): masses, kinetic energy and contact
# count against the ci run's checkpoint, then 300 steps.
find_program(GAVEL_LMP NAMES lmp)
if(GAVEL_LMP)
  add_test(NAME export.lammps
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/lammps_export_test.py
                   $<TARGET_FILE:gavel> ${GAVEL_LMP} ${_work}/ci.h5 ${_work}/lammps --steps 300)
  set_tests_properties(export.lammps PROPERTIES FIXTURES_REQUIRED ci_run TIMEOUT 300
                       ENVIRONMENT "OMP_NUM_THREADS=1")
else()
  message(WARNING "gavel: no lmp (LAMMPS); export.lammps is not registered (apt-get install lammps)")
endif()

# Snapshots and trajectories: a short ci run with the default snapshot schedule, its
# snapshot steps against /timeseries, `gavel export --all-snapshots` as extended XYZ and LAMMPS
# dump (read back with LAMMPS' read_dump when lmp is there) and as VTU, parsed back in Python.
set(_trajectories ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/trajectories_test.py
    $<TARGET_FILE:gavel> ${_work}/trajectories)
add_test(NAME export.trajectories.run COMMAND ${_trajectories} run)
set_tests_properties(export.trajectories.run PROPERTIES FIXTURES_SETUP trajectories_run TIMEOUT 300)
set(_lmp_option)
if(GAVEL_LMP)
  set(_lmp_option --lmp ${GAVEL_LMP})
endif()
foreach(_case schedule xyz_dump vtu)
  add_test(NAME export.trajectories.${_case} COMMAND ${_trajectories} ${_case} ${_lmp_option})
  set_tests_properties(export.trajectories.${_case} PROPERTIES FIXTURES_REQUIRED trajectories_run
                       TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1")
endforeach()

# `gavel analyze` on the ci run: the file's bytes unchanged, the preset's windows, the thin-window
# message with a window that fits.
add_test(NAME run.ci.analyze
         COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/analyze_ci_test.py $<TARGET_FILE:gavel>
                 ${_work}/ci.h5 ${_work}/analyze)
set_tests_properties(run.ci.analyze PROPERTIES FIXTURES_REQUIRED ci_run)
