# Validation cases and their CTest labels (style.md #7):
#   validation-quick: coarse versions that run in CI (a few minutes on 2 cores together);
#   validation-full:  the resolutions of the issues and of the README table (not in CI; run with
#                     ctest --test-dir build -L validation-full).
# Each case writes its figures to JSON; check_json.py compares them with bounds whose reasons are
# given beside them.
find_program(LBMIX_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT LBMIX_PYTHON)
  find_program(LBMIX_PYTHON NAMES python3)
endif()
set(VAL_OUT ${CMAKE_CURRENT_BINARY_DIR}/out)
file(MAKE_DIRECTORY ${VAL_OUT})

if("lbm" IN_LIST LBMIX_LIBRARIES)
  add_executable(lbm_stability lbm/stability.cpp)
  target_link_libraries(lbm_stability PRIVATE lbmix::lbm lbmix_options)
  # The default operator at the tank's viscosity: 64^3, U0 = 0.1, Re = U0 N/nu = 2133, 20 000 steps.
  add_test(NAME lbm_stability_full COMMAND lbm_stability --size 64 --steps 20000 --collision trt)
  set_tests_properties(lbm_stability_full PROPERTIES LABELS validation-full)
  # Coarse: 32^3 at the same viscosity and velocity (Re 1067), 4000 steps.
  add_test(NAME lbm_stability_quick COMMAND lbm_stability --size 32 --steps 4000 --collision trt)
  set_tests_properties(lbm_stability_quick PROPERTIES LABELS validation-quick)
endif()

if("ibm" IN_LIST LBMIX_LIBRARIES)
  # The tank's impeller as IB markers (CSV for validation/tank/plot_impeller.py) and its figures:
  # V_i/L^3 within 5 % of the paper's 0.0018 and the markers' area within 1 % of the exposed area.
  add_executable(impeller_markers tank/impeller_markers.cpp)
  target_link_libraries(impeller_markers PRIVATE lbmix::ibm CLI11::CLI11 lbmix_options)
  if(LBMIX_PYTHON)
    add_test(NAME impeller_markers_quick_run
             COMMAND impeller_markers --tank-side 120 --out ${VAL_OUT}/impeller_markers_L120.csv
                     --json ${VAL_OUT}/impeller_markers_quick.json)
    add_test(NAME impeller_markers_quick
             COMMAND ${LBMIX_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${VAL_OUT}/impeller_markers_quick.json
                     "volume_over_L3 >= 0.00171" "volume_over_L3 <= 0.00189" "marker_area_rel_error <= 0.01")
    set_tests_properties(impeller_markers_quick_run PROPERTIES LABELS validation-quick
                         FIXTURES_SETUP impeller_markers_quick_fx)
    set_tests_properties(impeller_markers_quick PROPERTIES LABELS validation-quick
                         FIXTURES_REQUIRED impeller_markers_quick_fx)
  endif()
endif()

if(TARGET lbmix AND LBMIX_PYTHON)
  set(CHECK ${LBMIX_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py)
  # A case = run lbmix writing JSON, then check the figures (a fixture pair so the check sees the run).
  function(lbmix_validation name label)
    cmake_parse_arguments(V "" "" "RUN;CHECK" ${ARGN})
    add_test(NAME ${name}_run COMMAND $<TARGET_FILE:lbmix> ${V_RUN} --json ${VAL_OUT}/${name}.json)
    add_test(NAME ${name} COMMAND ${CHECK} ${VAL_OUT}/${name}.json ${V_CHECK})
    set_tests_properties(${name}_run PROPERTIES LABELS ${label} FIXTURES_SETUP ${name}_fx)
    set_tests_properties(${name} PROPERTIES LABELS ${label} FIXTURES_REQUIRED ${name}_fx)
  endfunction()

  # --- quick (CI) -------------------------------------------------------------------------------
  # Calibration at a = 4, nu = 0.05 (short viscous time): the calibrated radius must hit the target
  # and the drag in boxes 3A and 5A must follow Sangani-Acrivos within 3 %: at 4 cells per radius
  # the IB surface is resolved by a few cells only, so the cross-box consistency of one a_g is
  # looser than the 2 % the full case (a = 6) must meet.
  # Bad command-line input: exit 2 at once with a message naming the option and its accepted range
  # (each case in the script; none may start a computation).
  add_test(NAME cli_bad_input_quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh
                                            $<TARGET_FILE:lbmix> ${VAL_OUT}/cli_bad_input)
  set_tests_properties(cli_bad_input_quick PROPERTIES LABELS validation-quick TIMEOUT 300)
  lbmix_validation(calibrate_quick validation-quick
    RUN calibrate --radius 4 --nu 0.05
    CHECK "hydrodynamic_radius >= 3.99" "hydrodynamic_radius <= 4.01" "sa_drag_rel_error_max <= 0.03")
  # ten Cate E1 and E4 at d = 8 cells (half the default resolution). Measured errors at this
  # resolution are 0.2 % (E1) and 1.7 % (E4); the bound 5 % leaves room for the resolution
  # dependence of the uncalibrated radius offset while still failing for any physics error (a
  # missing buoyancy, lubrication or internal-fluid term changes u_max by 15 % or more). The sphere
  # must end on the floor without overlap (min_gap >= 0) and without rebound (< 2 % of u_max).
  lbmix_validation(settle_E1_quick validation-quick
    RUN settle --case E1 --diameter-cells 8
    CHECK "u_max_rel_error <= 0.05" "min_gap_m >= 0" "max_rebound_m_s <= 0.0007" "final_gap_m <= 0.001")
  lbmix_validation(settle_E4_quick validation-quick
    RUN settle --case E4 --diameter-cells 8
    CHECK "u_max_rel_error <= 0.05" "min_gap_m >= 0" "max_rebound_m_s <= 0.0024" "final_gap_m <= 0.001")

  # Crash test of the run driver: a coupled run killed with SIGKILL at three random moments, run.h5
  # readable after each kill, resumed each time; the final output must equal an uninterrupted run's
  # bit for bit (no tolerance: restarts are exact by design).
  add_test(NAME restart_kill_resume_quick
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/restart/kill_and_resume.sh $<TARGET_FILE:lbmix> ${VAL_OUT}/kill_resume)
  set_tests_properties(restart_kill_resume_quick PROPERTIES LABELS validation-quick)
  # The demo tank: 60 steps on 1 thread = 30 on 2 threads resumed to 60, bit for bit (run.h5 with the
  # tank diagnostics, XDMF, summary.json).
  add_test(NAME tank_restart_threads_quick
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tank/restart_threads.sh $<TARGET_FILE:lbmix> ${VAL_OUT}/tank_restart)
  set_tests_properties(tank_restart_threads_quick PROPERTIES LABELS validation-quick)

  # --- full (not in CI) ---------------------------------------------------------------------------
  # The paper's calibrations (a = 6 and 7 at nu = 0.003); drag check within 2 % (issue 5).
  lbmix_validation(calibrate_a6 validation-full
    RUN calibrate --radius 6 --nu 0.003
    CHECK "sa_drag_rel_error_max <= 0.02")
  lbmix_validation(calibrate_a7 validation-full
    RUN calibrate --radius 7 --nu 0.003
    CHECK "sa_drag_rel_error_max <= 0.02")
  # ten Cate E1-E4 at the default resolution: u_max within 3 % of Table 2 (issue 5; waLBerla
  # accepts 10 %).
  foreach(c E1 E2 E3 E4)
    lbmix_validation(settle_${c} validation-full
      RUN settle --case ${c}
      CHECK "u_max_rel_error <= 0.03" "min_gap_m >= 0")
  endforeach()
endif()

# --- near contact (validation/near_contact/README.md) --------------------------------------------
if(TARGET lbmix AND LBMIX_PYTHON)
  set(NC ${CMAKE_CURRENT_SOURCE_DIR}/near_contact)
  # A case = lbmix run, then a Python script turning run.h5 into flat JSON figures, then the check.
  function(lbmix_near_contact name label case script)
    cmake_parse_arguments(V "" "" "CHECK" ${ARGN})
    add_test(NAME ${name}_run COMMAND $<TARGET_FILE:lbmix> run ${NC}/cases/${case} --output ${VAL_OUT}/${name}
                                      --overwrite --quiet)
    add_test(NAME ${name}_figures COMMAND ${LBMIX_PYTHON} ${NC}/${script} ${VAL_OUT}/${name} --json
                                          ${VAL_OUT}/${name}.json)
    add_test(NAME ${name} COMMAND ${CHECK} ${VAL_OUT}/${name}.json ${V_CHECK})
    set_tests_properties(${name}_run PROPERTIES LABELS ${label} FIXTURES_SETUP ${name}_run_fx)
    set_tests_properties(${name}_figures PROPERTIES LABELS ${label} FIXTURES_REQUIRED ${name}_run_fx
                                                    FIXTURES_SETUP ${name}_fx)
    set_tests_properties(${name} PROPERTIES LABELS ${label} FIXTURES_REQUIRED ${name}_fx)
  endfunction()
  # Pair stability (a = 4, rho_p/rho_f = 1.16, tau = 1), ~1 min together. The issue's bound: the
  # largest separating speed at most a fifth of the approach speed (the explicit update threw the
  # spheres apart at several times it; an elastic hard-sphere bounce would give 1). "At rest against
  # each other": the final gap within the near-contact range (< 0.05 a; measured 1e-6 a resting on
  # the fixed sphere under gravity, 0.008 a for the launched pair) and the final relative speed
  # below 1 % of the approach (measured 1e-3 and 2e-7).
  lbmix_near_contact(near_contact_fall_onto_fixed validation-quick pair_fall_onto_fixed.toml pair_stability.py
    CHECK "separating_over_approach <= 0.2" "final_gap_over_a <= 0.05" "final_speed_over_approach <= 0.01")
  lbmix_near_contact(near_contact_launched_pair validation-quick pair_launched.toml pair_stability.py
    CHECK "separating_over_approach <= 0.2" "final_gap_over_a <= 0.05" "final_speed_over_approach <= 0.01")
  # Wall approach, coarse (a = 6, tau = 1, Re = 0.36, box 8a x 8a x 12a, ~1 min): resolved +
  # lubrication against Brenner at s/a = 0.5 ... 0.05, the issue's 5 %. The coarse box adds +1.5 %
  # at 0.5 a and less below (measured against a 16a x 16a x 24a box), the grid-locking oscillation
  # of the IB force is +-1 %, the model's fit residual ~2 %: 5 % holds with that margin, while Eq. 4
  # (+10 % at 0.1 a) and the resolved force alone (-59 % at 0.05 a) fail it.
  lbmix_near_contact(near_contact_wall_quick validation-quick wall_approach_quick.toml approach.py
    CHECK "max_dev_recorded_near <= 0.05")
endif()

# Output that ParaView and Python open right (validation/paraview/).
if(TARGET lbmix AND LBMIX_PYTHON)
  add_subdirectory(paraview)
endif()
