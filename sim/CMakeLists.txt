# lightcap::sim: the studio simulator (scenario → features/images + ground truth). Depends on common/ only.
set(sim_render_sources render/random.cc render/pixel_ray_map.cc render/witness_renderer.cc render/yuv.cc
    render/probe_renderer.cc render/hdr_io.cc render/bracket.cc)
set(sim_sources streams.cc scenario_yaml.cc observation.cc studio_generator.cc features.cc image_output.cc
    session_writer.cc)
# The default scenario built into the program (sim/default_scenario.h); re-generated when the YAML changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/default.yaml)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/default.yaml LIGHTCAP_DEFAULT_SCENARIO_TEXT)
configure_file(default_scenario.cc.in ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cc @ONLY)
list(APPEND sim_sources ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cc)
lightcap_add_library(sim SOURCES ${sim_sources} ${sim_render_sources}
  PUBLIC_DEPS lightcap::common opencv_imgproc opencv_imgcodecs
  PRIVATE_DEPS yaml-cpp)
