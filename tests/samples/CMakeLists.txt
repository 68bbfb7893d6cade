# Sample tests (label: samples): the engine loop's output, facet-talk end to end (mp4 durations,
# Mandarin, errors), the portable animation in three.js and the Khronos validator, and facet-view's
# headless screenshot against the CPU synthesizer.
set(samples_bin ${CMAKE_CURRENT_BINARY_DIR})
set(samples_subject ${samples_bin}/samples_subject.glb)

# A 32-prototype, 8-mode synthetic subject written at test time (format::make_synthetic_asset).
add_test(NAME samples.subject
         COMMAND facet-golden --out ${samples_subject} --prototypes 32 --modes 8 --layout 256x192
                 --frame 320x240 --grid 17x13)
set_tests_properties(samples.subject PROPERTIES LABELS samples FIXTURES_SETUP samples_subject)

if(TARGET facet-engine-loop)
  add_executable(check_engine_loop check_engine_loop.cpp)
  facet_set_warnings(check_engine_loop)
  add_test(NAME samples.engine_loop
           COMMAND check_engine_loop $<TARGET_FILE:facet-engine-loop> ${samples_subject}
                   ${CMAKE_CURRENT_SOURCE_DIR}/mama_papa.lab)
  add_test(NAME samples.engine_loop_bad_lab
           COMMAND facet-engine-loop ${samples_subject} ${CMAKE_CURRENT_SOURCE_DIR}/missing.lab)
  set_tests_properties(samples.engine_loop PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject)
  set_tests_properties(samples.engine_loop_bad_lab PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       WILL_FAIL TRUE)
  # Bad usage names its reason; a directory in place of the asset is an I/O error, not a crash.
  add_test(NAME samples.engine_loop_bad_rate
           COMMAND facet-engine-loop ${samples_subject} ${CMAKE_CURRENT_SOURCE_DIR}/mama_papa.lab --rate abc)
  set_tests_properties(samples.engine_loop_bad_rate PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "--rate needs ticks per second, a number in \\(0, 1000\\], got 'abc'")
  add_test(NAME samples.engine_loop_directory_asset
           COMMAND facet-engine-loop ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/mama_papa.lab)
  set_tests_properties(samples.engine_loop_directory_asset PROPERTIES LABELS samples
                       PASS_REGULAR_EXPRESSION "loading the avatar failed \\(IO_ERROR\\): .*: not a regular file")
endif()

if(TARGET facet-talk)
  add_test(NAME samples.talk
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/talk_test.sh $<TARGET_FILE:facet-talk> ${samples_subject}
                   ${samples_bin}/talk ${CMAKE_CURRENT_SOURCE_DIR}/check_mp4.sh)
  set_tests_properties(samples.talk PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject TIMEOUT 300)
  # Clear errors: empty text, not a Facet asset, ffmpeg missing (PATH without it).
  add_test(NAME samples.talk_empty_text
           COMMAND facet-talk ${samples_subject} --text " " -o ${samples_bin}/empty.mp4)
  set_tests_properties(samples.talk_empty_text PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "the text is empty")
  add_test(NAME samples.talk_bad_threads
           COMMAND facet-talk ${samples_subject} --text "Hi" --threads -1 -o ${samples_bin}/threads.mp4)
  set_tests_properties(samples.talk_bad_threads PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "--threads needs a whole number from 1 to 256, got '-1'")
  add_test(NAME samples.talk_not_facet_asset
           COMMAND facet-talk ${CMAKE_CURRENT_SOURCE_DIR}/mama_papa.lab --text "Hi" -o ${samples_bin}/x)
  set_tests_properties(samples.talk_not_facet_asset PROPERTIES LABELS samples
                       PASS_REGULAR_EXPRESSION "is not a Facet asset")
  add_test(NAME samples.talk_no_ffmpeg
           COMMAND ${CMAKE_COMMAND} -E env PATH=${samples_bin}/no-such-dir
                   $<TARGET_FILE:facet-talk> ${samples_subject} --text "Hi" -o ${samples_bin}/noff.mp4)
  set_tests_properties(samples.talk_no_ffmpeg PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "ffmpeg program is not on PATH")

  # Portable animation: facet-talk --gltf, then three.js (AnimationMixer) and glTF-Validator.
  add_test(NAME samples.animation_write
           COMMAND facet-talk ${samples_subject} --text "Mama made a big pie." --size 64x48 -q
                   -o ${samples_bin}/animation_frames --gltf ${samples_bin}/animation.glb)
  set_tests_properties(samples.animation_write PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       FIXTURES_SETUP samples_animation)
  find_program(FACET_NODE node)
  if(FACET_NODE)
    add_test(NAME samples.animation_three
             COMMAND ${FACET_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/animation_three.mjs ${samples_bin}/animation.glb)
    add_test(NAME samples.animation_validator
             COMMAND ${FACET_NODE} ${FACET_TEST_DATA_DIR}/consumers/gltf_validator.mjs ${samples_bin}/animation.glb)
    set_tests_properties(samples.animation_three samples.animation_validator PROPERTIES LABELS samples
                         FIXTURES_REQUIRED samples_animation SKIP_RETURN_CODE 77)
  endif()
endif()

# facet-view: headless screenshots against the CPU synthesizer, under Xvfb (GLFW) and with EGL
# surfaceless (no display).
if(TARGET facet-view)
  add_executable(check_view_vs_cpu check_view_vs_cpu.cpp)
  target_link_libraries(check_view_vs_cpu PRIVATE facet::sdk facet::format)
  facet_set_warnings(check_view_vs_cpu)
  find_program(FACET_XVFB_RUN xvfb-run)
  if(FACET_XVFB_RUN)
    file(MAKE_DIRECTORY ${samples_bin}/view_glfw)
    add_test(NAME samples.view_vs_cpu_xvfb
             COMMAND ${FACET_XVFB_RUN} -a $<TARGET_FILE:check_view_vs_cpu> $<TARGET_FILE:facet-view>
                     ${samples_subject} ${samples_bin}/view_glfw glfw)
    set_tests_properties(samples.view_vs_cpu_xvfb PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                         TIMEOUT 240)
  endif()
  file(MAKE_DIRECTORY ${samples_bin}/view_egl)
  add_test(NAME samples.view_vs_cpu_egl
           COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
                   $<TARGET_FILE:check_view_vs_cpu> $<TARGET_FILE:facet-view> ${samples_subject}
                   ${samples_bin}/view_egl egl)
  set_tests_properties(samples.view_vs_cpu_egl PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       TIMEOUT 240)
  # The committed golden asset (4 prototypes, 3 modes, 160x120 capture rendered at 320x240).
  if(EXISTS ${FACET_TEST_DATA_DIR}/golden/facet_golden_v1.glb)
    file(MAKE_DIRECTORY ${samples_bin}/view_golden)
    add_test(NAME samples.view_vs_cpu_golden
             COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
                     $<TARGET_FILE:check_view_vs_cpu> $<TARGET_FILE:facet-view>
                     ${FACET_TEST_DATA_DIR}/golden/facet_golden_v1.glb ${samples_bin}/view_golden egl)
    set_tests_properties(samples.view_vs_cpu_golden PROPERTIES LABELS samples TIMEOUT 240)
  endif()
  # The same comparison on any other subject, e.g. an exported one:
  #   cmake -DFACET_SAMPLES_EXTRA_SUBJECT=demo-out/subject.glb ...
  set(FACET_SAMPLES_EXTRA_SUBJECT "" CACHE FILEPATH "a further .glb for samples.view_vs_cpu_extra")
  if(FACET_SAMPLES_EXTRA_SUBJECT)
    file(MAKE_DIRECTORY ${samples_bin}/view_extra)
    add_test(NAME samples.view_vs_cpu_extra
             COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
                     $<TARGET_FILE:check_view_vs_cpu> $<TARGET_FILE:facet-view> ${FACET_SAMPLES_EXTRA_SUBJECT}
                     ${samples_bin}/view_extra egl)
    set_tests_properties(samples.view_vs_cpu_extra PROPERTIES LABELS samples TIMEOUT 240)
  endif()
  # --context auto without a display: the screenshot goes through EGL by itself.
  add_test(NAME samples.view_auto_headless
           COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
                   $<TARGET_FILE:facet-view> ${samples_subject} --screenshot ${samples_bin}/auto.png)
  set_tests_properties(samples.view_auto_headless PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "EGL surfaceless.*wrote")
  # Clear errors: not a Facet asset; a parameter file of the wrong length.
  add_test(NAME samples.view_not_facet_asset
           COMMAND facet-view ${CMAKE_CURRENT_SOURCE_DIR}/mama_papa.lab --context egl --screenshot ${samples_bin}/x.png)
  set_tests_properties(samples.view_not_facet_asset PROPERTIES LABELS samples
                       PASS_REGULAR_EXPRESSION "is not a Facet asset")
  add_test(NAME samples.view_bad_params
           COMMAND facet-view ${samples_subject} --params ${CMAKE_CURRENT_SOURCE_DIR}/mama_papa.lab --context egl
                   --screenshot ${samples_bin}/x.png)
  set_tests_properties(samples.view_bad_params PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "is not a finite number|values; this avatar needs")
  # --frames without --screenshot used to open a window and wait; a .jpg name got PNG bytes.
  add_test(NAME samples.view_frames_need_screenshot COMMAND facet-view ${samples_subject} --frames 3)
  add_test(NAME samples.view_screenshot_is_png
           COMMAND facet-view ${samples_subject} --context egl --screenshot ${samples_bin}/x.jpg)
  set_tests_properties(samples.view_frames_need_screenshot PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "--frames counts the frames of --screenshot" TIMEOUT 30)
  set_tests_properties(samples.view_screenshot_is_png PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject
                       PASS_REGULAR_EXPRESSION "give a name ending in .png" TIMEOUT 30)
endif()

# png_compare: PSNR / mean |diff| of two PNGs with bounds (used by the scripts below).
add_executable(png_compare png_compare.cpp)
target_link_libraries(png_compare PRIVATE facet::format)
# A bound without a value used to pass; a folder in place of an image aborted.
add_test(NAME samples.png_compare_bound_needs_a_value
         COMMAND png_compare ${CMAKE_SOURCE_DIR}/docs/images/sdk-three-poses.png
                 ${CMAKE_SOURCE_DIR}/docs/images/sdk-three-poses.png --min-psnr)
set_tests_properties(samples.png_compare_bound_needs_a_value PROPERTIES LABELS samples WILL_FAIL TRUE)
add_test(NAME samples.png_compare_folder
         COMMAND png_compare ${CMAKE_SOURCE_DIR}/docs ${CMAKE_SOURCE_DIR}/docs/images/sdk-three-poses.png)
set_tests_properties(samples.png_compare_folder PROPERTIES LABELS samples
                     PASS_REGULAR_EXPRESSION "cannot read .* as PNG")
facet_set_warnings(png_compare)

if(TARGET facet-talk AND TARGET facet-view)
  # --pose turns the head: first frame as without turning, last frame = facet-view at yaw1.
  add_test(NAME samples.talk_pose
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/talk_pose_test.sh $<TARGET_FILE:facet-talk> $<TARGET_FILE:facet-view>
                   $<TARGET_FILE:png_compare> ${samples_subject} ${samples_bin}/talk_pose)
  set_tests_properties(samples.talk_pose PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject TIMEOUT 240)
endif()
if(TARGET facet-view AND FACET_XVFB_RUN)
  # The interactive loop in an Xvfb window: sentences from stdin, then /quit.
  add_test(NAME samples.view_window
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/view_window_test.sh $<TARGET_FILE:facet-view> ${samples_subject})
  set_tests_properties(samples.view_window PROPERTIES LABELS samples FIXTURES_REQUIRED samples_subject TIMEOUT 120)
endif()
