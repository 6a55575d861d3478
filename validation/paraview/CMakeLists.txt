# Output conventions (issue 12): what ParaView and Python read from an `lbmix run` output.
#   paraview_output_quick: the XDMF files opened with ParaView's default reader under pvbatch
#     (vectors as 3-component arrays, times, sphere attributes, Glyph at true radii) and two
#     rendered PNGs (out/paraview/png/); SKIPPED, saying so, without pvbatch or xvfb-run.
#   output_units_quick: every float dataset of run.h5 (run and tank demo) has `units`; SKIPPED
#     without h5py.
# Both take a few seconds.
add_test(NAME paraview_output_quick
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_paraview_check.sh $<TARGET_FILE:lbmix> ${VAL_OUT}/paraview)
set_tests_properties(paraview_output_quick PROPERTIES LABELS "validation-quick;output" SKIP_RETURN_CODE 77
                     TIMEOUT 300)
add_test(NAME output_units_quick
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_units_check.sh $<TARGET_FILE:lbmix> ${LBMIX_PYTHON}
                 ${VAL_OUT}/units)
set_tests_properties(output_units_quick PROPERTIES LABELS "validation-quick;output" SKIP_RETURN_CODE 77
                     TIMEOUT 300)
