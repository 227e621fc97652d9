# gen/: the code generator (codegen/, a library) and the amcgen command line (*.cc here).
file(GLOB AMCGEN_CODEGEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/codegen/*.cc)
# templates/ and targets/ are compiled into the binary (embedded_templates(), embedded_targets()).
function(amcgen_embed dir func header out)
  file(GLOB_RECURSE files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/${dir} -DOUT=${out} -DFUNC=${func} -DHEADER=${header}
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedTemplates.cmake
    DEPENDS ${files} ${PROJECT_SOURCE_DIR}/cmake/EmbedTemplates.cmake
    COMMENT "Embedding ${dir}/")
endfunction()
amcgen_embed(templates embedded_templates codegen/render.h ${CMAKE_CURRENT_BINARY_DIR}/embedded_templates.cc)
amcgen_embed(targets embedded_targets codegen/target.h ${CMAKE_CURRENT_BINARY_DIR}/embedded_targets.cc)
add_library(amcgen_codegen STATIC ${AMCGEN_CODEGEN_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_templates.cc
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_targets.cc)
target_include_directories(amcgen_codegen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The bit-accurate model includes the generated code's primitives (templates/partials/primitives.hpp).
target_include_directories(amcgen_codegen PRIVATE ${PROJECT_SOURCE_DIR}/templates)
target_include_directories(amcgen_codegen SYSTEM PRIVATE ${KAINJOW_MUSTACHE_INCLUDE_DIR})
target_link_libraries(amcgen_codegen PUBLIC amcgen_sim ${CMAKE_DL_LIBS} PRIVATE amcgen_warnings)
# IEEE arithmetic exactly as written, like the generated code (templates/package_CMakeLists.txt.mustache).
set(AMCGEN_CODEGEN_FP_OPTIONS -ffp-contract=off -fno-fast-math)
set(AMCGEN_CODEGEN_FP_OPTIONS ${AMCGEN_CODEGEN_FP_OPTIONS} PARENT_SCOPE)  # and gen_tests (tests/CMakeLists.txt)
target_compile_options(amcgen_codegen PRIVATE ${AMCGEN_CODEGEN_FP_OPTIONS})
# Unity sources (CMakeLists.txt): the bit-accurate models each include the generated code's primitives
# (templates/partials/primitives.hpp, which has no include guard, as it is pasted into generated
# files): the fixed-point one is compiled on its own.
set_source_files_properties(codegen/fixed_interpret.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
amcgen_pch_target(amcgen_codegen_pch OPTIONS ${AMCGEN_CODEGEN_FP_OPTIONS})
amcgen_precompiled(amcgen_codegen_pch amcgen_codegen)

file(GLOB AMCGEN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(amcgen ${AMCGEN_CLI_SOURCES})
target_link_libraries(amcgen PRIVATE amcgen_codegen amcgen_ident amcgen_warnings CLI11::CLI11)
amcgen_precompiled(amcgen_pch amcgen)
# build/<preset>/amcgen, where the README's scripts call it.
set_target_properties(amcgen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The command files share most of their code (CLI11, header-only, and the design's JSON): two unity
# sources of eight instead of sixteen files.
set_target_properties(amcgen PROPERTIES UNITY_BUILD_BATCH_SIZE 8)
