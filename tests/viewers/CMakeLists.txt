# Independent readers load litbake's PLY, OBJ and glTF outputs and compare
# counts and colours with what litbake wrote (docs/viewers.md, "Checked in other
# software"). make_viewer_files writes the files and expected.json once
# (fixture); each reader is its own test and SKIPs (exit 77) when its
# program is not installed.
set(LITBAKE_VIEWER_FILES ${CMAKE_CURRENT_BINARY_DIR}/files)

add_executable(litbake_make_viewer_files make_viewer_files.cpp)
target_link_libraries(litbake_make_viewer_files PRIVATE litbake litbake_extras litbake_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(litbake_make_viewer_files PRIVATE LITBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME viewers.make_files COMMAND litbake_make_viewer_files ${LITBAKE_VIEWER_FILES})
set_tests_properties(viewers.make_files PROPERTIES FIXTURES_SETUP viewer_files)

# assimp (Debian libassimp-dev): PLY, OBJ, glb, gltf.
find_package(assimp CONFIG)
if(assimp_FOUND)
  add_executable(litbake_assimp_check assimp_check.cpp)
  target_link_libraries(litbake_assimp_check PRIVATE litbake litbake_extras litbake_warnings assimp::assimp
    nlohmann_json::nlohmann_json GTest::gtest)
  add_test(NAME viewers.assimp COMMAND litbake_assimp_check ${LITBAKE_VIEWER_FILES})
  set_tests_properties(viewers.assimp PROPERTIES FIXTURES_REQUIRED viewer_files TIMEOUT 300)
else()
  add_test(NAME viewers.assimp COMMAND sh -c "echo 'SKIP: libassimp-dev is not installed'; exit 77")
  set_tests_properties(viewers.assimp PROPERTIES SKIP_RETURN_CODE 77)
endif()

# three.js (npm three + playwright-core) in headless Chromium (Debian chromium).
add_test(NAME viewers.threejs
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/three/check.sh ${CMAKE_CURRENT_SOURCE_DIR}/three
          ${CMAKE_CURRENT_BINARY_DIR}/three run.mjs ${LITBAKE_VIEWER_FILES})
set_tests_properties(viewers.threejs PROPERTIES FIXTURES_REQUIRED viewer_files SKIP_RETURN_CODE 77 TIMEOUT 600)
# The other way: glTF that three.js's GLTFExporter writes, read and baked by litbake.
# Its own work folder: two npm installs into one folder at once would collide.
add_test(NAME viewers.threejs_export
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/three/check.sh ${CMAKE_CURRENT_SOURCE_DIR}/three
          ${CMAKE_CURRENT_BINARY_DIR}/three-export export.mjs $<TARGET_FILE:litbake_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/three-export/files)
set_tests_properties(viewers.threejs_export PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# three.js renders baked Khronos samples: the texture modulated by the lit colour (render.mjs).
add_test(NAME viewers.threejs_render
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/three/check.sh ${CMAKE_CURRENT_SOURCE_DIR}/three
          ${CMAKE_CURRENT_BINARY_DIR}/three-render render.mjs $<TARGET_FILE:litbake_cli>
          /usr/share/assimp/models/glTF2 ${CMAKE_CURRENT_BINARY_DIR}/three-render/files)
set_tests_properties(viewers.threejs_render PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# Blender (Debian blender): its own PLY, OBJ and glTF importers.
find_program(LITBAKE_BLENDER blender)
if(LITBAKE_BLENDER)
  add_test(NAME viewers.blender
    COMMAND ${LITBAKE_BLENDER} -b --factory-startup --python-exit-code 1
            --python ${CMAKE_CURRENT_SOURCE_DIR}/blender_check.py -- ${LITBAKE_VIEWER_FILES})
  set_tests_properties(viewers.blender PROPERTIES FIXTURES_REQUIRED viewer_files TIMEOUT 600
    ENVIRONMENT "BLENDER_USER_CONFIG=${CMAKE_CURRENT_BINARY_DIR}/blender-config;BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/blender-scripts")
  # Cycles on the CPU renders a baked BoxTextured: the texture modulated by the lit colour.
  add_test(NAME viewers.blender_render
    COMMAND ${LITBAKE_BLENDER} -b --factory-startup --python-exit-code 1
            --python ${CMAKE_CURRENT_SOURCE_DIR}/blender_render.py -- $<TARGET_FILE:litbake_cli>
            /usr/share/assimp/models/glTF2 ${CMAKE_CURRENT_BINARY_DIR}/blender-render)
  set_tests_properties(viewers.blender_render PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "BLENDER_USER_CONFIG=${CMAKE_CURRENT_BINARY_DIR}/blender-config;BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/blender-scripts")
else()
  add_test(NAME viewers.blender COMMAND sh -c "echo 'SKIP: blender is not installed'; exit 77")
  set_tests_properties(viewers.blender PROPERTIES SKIP_RETURN_CODE 77)
  add_test(NAME viewers.blender_render COMMAND sh -c "echo 'SKIP: blender is not installed'; exit 77")
  set_tests_properties(viewers.blender_render PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The Khronos glTF-Validator (npm gltf-validator) over every glTF file that
# bakes of glTF assets and of litbake's own meshes write (validator/check.sh).
add_test(NAME gltf.validator
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/validator/check.sh ${CMAKE_CURRENT_SOURCE_DIR}/validator
          ${CMAKE_CURRENT_BINARY_DIR}/validator $<TARGET_FILE:litbake_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(gltf.validator PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
