# config/: the one configuration schema (schema.toml) and its generator (gen_config.py, plain
# python3 >= 3.11). lib/CMakeLists.txt generates the compiled-in defaults with it, the runtime its
# configuration key table (crane_config_schema_sources). Outputs are in the build tree only.
set(CRANE_CONFIG_DIR ${CMAKE_CURRENT_LIST_DIR})
set(CRANE_CONFIG_GEN ${CRANE_CONFIG_DIR}/gen_config.py)
file(GLOB CRANE_CONFIG_GEN_DEPS CONFIGURE_DEPENDS ${CRANE_CONFIG_DIR}/craneconfig/*.py)
list(APPEND CRANE_CONFIG_GEN_DEPS ${CRANE_CONFIG_GEN} ${CRANE_CONFIG_DIR}/schema.toml)
if(CRANE_PYTHON)
  set(CRANE_CONFIG_PYTHON ${CRANE_PYTHON})
else()
  set(CRANE_CONFIG_PYTHON ${Python3_EXECUTABLE})
endif()

# lib/'s default parameter sets from crane.ini: OUT_C is the generated source.
function(crane_config_lib_defaults out_c)
  add_custom_command(
    OUTPUT ${out_c}
    COMMAND ${CRANE_CONFIG_PYTHON} ${CRANE_CONFIG_GEN} lib-defaults ${CRANE_CONFIG_DIR}/crane.ini ${out_c}
    DEPENDS ${CRANE_CONFIG_GEN_DEPS} ${CRANE_CONFIG_DIR}/crane.ini
    COMMENT "gen_config.py: lib/'s default parameter sets from config/crane.ini"
    VERBATIM)
endfunction()

# The runtime's key table (config_schema.h / .c) compiled into TARGET, its header on TARGET's private
# include path; the custom target crane_config_schema builds the pair alone (tools/analyzer.sh).
function(crane_config_schema_sources target)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/config_schema)
  add_custom_command(
    OUTPUT ${dir}/config_schema.h ${dir}/config_schema.c
    COMMAND ${CRANE_CONFIG_PYTHON} ${CRANE_CONFIG_GEN} c-keys ${dir}
    DEPENDS ${CRANE_CONFIG_GEN_DEPS}
    COMMENT "gen_config.py: the runtime's configuration key table from config/schema.toml"
    VERBATIM)
  add_custom_target(crane_config_schema DEPENDS ${dir}/config_schema.h ${dir}/config_schema.c)
  target_sources(${target} PRIVATE ${dir}/config_schema.c)
  target_include_directories(${target} PRIVATE ${dir})
  add_dependencies(${target} crane_config_schema)
endfunction()
