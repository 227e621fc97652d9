# The design library by layer. Each layer is one static library of amcgen/<layer>/*.cc and may use
# only the layers below it:
#   numerics   linear algebra and system norms (Eigen, SuiteSparse, NLopt for the disk-margin search)
#   model      the spec, the arm and vehicle models, file input/output (yaml-cpp, nlohmann-json)
#   control    the flight code's double-precision reference: per step no heap, no exceptions (Eigen only)
#   synthesis  the design steps run once at design time (NLopt, Ipopt)
#   ident      re-identification of the hover model from flight logs (NLopt), beside synthesis
#   sim        the closed-loop simulator and everything that flies a scenario
# amcgen_layer(<name> [<precompiled header target>]): default amcgen_pch (cmake/Precompiled.cmake).
function(amcgen_layer name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/amcgen/${name}/*.cc)
  add_library(amcgen_${name} STATIC ${sources})
  target_include_directories(amcgen_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(amcgen_${name} PRIVATE amcgen_warnings)
  set(pch amcgen_pch ${ARGN})
  list(GET pch -1 pch)
  amcgen_precompiled(${pch} amcgen_${name})
endfunction()

amcgen_layer(numerics)
target_link_libraries(amcgen_numerics PUBLIC Eigen3::Eigen fmt::fmt PRIVATE NLopt::nlopt SuiteSparse::UMFPACK)

amcgen_layer(model)
target_link_libraries(amcgen_model PUBLIC amcgen_numerics yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(amcgen_model PUBLIC AMCGEN_VERSION="${PROJECT_VERSION}"
  AMCGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

amcgen_pch_target(amcgen_control_pch FLIGHT)
amcgen_layer(control amcgen_control_pch)
# Eigen only: control/ may include the header-only model/arm_model.h, and links nothing of model/.
target_link_libraries(amcgen_control PUBLIC Eigen3::Eigen)

amcgen_layer(synthesis)
target_link_libraries(amcgen_synthesis PUBLIC amcgen_control amcgen_model PRIVATE NLopt::nlopt PkgConfig::IPOPT)
target_include_directories(amcgen_synthesis SYSTEM PUBLIC ${KAINJOW_MUSTACHE_INCLUDE_DIR})

amcgen_layer(ident)
target_link_libraries(amcgen_ident PUBLIC amcgen_model PRIVATE NLopt::nlopt)

amcgen_layer(sim)
target_link_libraries(amcgen_sim PUBLIC amcgen_synthesis)
# The shipped scenarios are compiled in (embedded_scenarios(), scenario.h): a relocated binary has them.
file(GLOB AMCGEN_SCENARIO_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/design/scenarios/*)
set(AMCGEN_EMBEDDED_SCENARIOS ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cc)
add_custom_command(OUTPUT ${AMCGEN_EMBEDDED_SCENARIOS}
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/design/scenarios -DOUT=${AMCGEN_EMBEDDED_SCENARIOS}
          -DFUNC=embedded_scenarios -DHEADER=amcgen/sim/scenario.h -DNAMESPACE=amcgen
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedTemplates.cmake
  DEPENDS ${AMCGEN_SCENARIO_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedTemplates.cmake
  COMMENT "Embedding design/scenarios/")
target_sources(amcgen_sim PRIVATE ${AMCGEN_EMBEDDED_SCENARIOS})
