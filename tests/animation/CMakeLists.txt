kobito_test(animation_tests LABEL unit
  SOURCES skeleton_test.cpp keyframe_set_test.cpp validation_test.cpp state_map_test.cpp
    animator_test.cpp containment_test.cpp
  LIBS kobito::animation)

kobito_fuzz(keyframe_set_fuzz SOURCES keyframe_set_fuzz.cpp LIBS kobito::animation
            CORPUS ${PROJECT_SOURCE_DIR}/config/default/keyframes
            DICT ${PROJECT_SOURCE_DIR}/tests/fuzz/toml.dict)
# glTF loading (the character model, keyframe poses): seeds the default model, kick.gltf and a
# tiny .gltf and .glb (data/animation/gltf_corpus); the TOML files beside them are noise to it.
kobito_fuzz(model_fuzz SOURCES model_fuzz.cpp LIBS kobito::animation
            CORPUS ${PROJECT_SOURCE_DIR}/config/default/models ${PROJECT_SOURCE_DIR}/tests/data/animation
            DICT ${PROJECT_SOURCE_DIR}/tests/fuzz/gltf.dict)


# `kobito keyframes` through the built binary: the exit codes and messages a designer sees.
set(KEYFRAMES ${PROJECT_SOURCE_DIR}/config/default/keyframes)
set(BAD ${CMAKE_CURRENT_SOURCE_DIR}/../data/animation)
function(keyframes_cli name code args expect)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:kobito> -DARGS=${args}
           -DCODE=${code} -DEXPECT=${expect} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
  set_tests_properties(${name} PROPERTIES LABELS integration)
endfunction()
keyframes_cli(KeyframesCli.CheckPrintsAxesAndCount 0 "keyframes|check|${KEYFRAMES}/walk.toml"
  "set 'walk' is valid: 37 keyframes, 15 joints.*theta_x +\\[-180, 180\\] deg, wrapping; keyframes at -90, -45, 0, 45, 90, 180")
keyframes_cli(KeyframesCli.CheckNamesFileLineAndKeyframe 2 "keyframes|check|${BAD}/unsorted.toml"
  "unsorted.toml:10: set 'bad', keyframe 1: unsorted coordinates: z = 0.25 comes after z = 0.5")
keyframes_cli(KeyframesCli.EvalPrintsThePose 0 "keyframes|eval|${KEYFRAMES}/walk.toml|--at|0,0.25,0,0"
  "set 'walk' at x = 0, z = 0.25, theta_x = 0 deg.*shin_r[ .0-9-]+ 40.00")
keyframes_cli(KeyframesCli.EvalOfABadFileIsABadInput 2 "keyframes|eval|${BAD}/nan.toml|--at|0,0,0,0"
  "nan.toml:8: keyframe.0..joints.head: element 0 is not a finite number")
keyframes_cli(KeyframesCli.EvalNeedsFourCoordinates 2 "keyframes|eval|${KEYFRAMES}/walk.toml|--at|0,0"
  "--at")
