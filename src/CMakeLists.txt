# Four layers, one STATIC target each, all with the include root src/
# (README.md, Layout). tests/layering/ checks that no file includes a layer
# its target does not depend on, and links each target alone.

# Self-contained numerical modules of the library, each its own STATIC target
# with its own test binary (tests/CMakeLists.txt), so each builds and tests
# without the rest: wheel-rail contact (profiles, geometry tables, conicity,
# Hertz, creep laws) and the signal indices (spectra, ride indices, EN 14363).
# They depend on nothing else of the project.
set(RAILSTAB_MODULES contact indices)
foreach(module ${RAILSTAB_MODULES})
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cc)
  file(GLOB module_data CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/${module}/*)
  set(module_embedded)
  foreach(input ${module_data})
    get_filename_component(data_name ${input} NAME)
    string(MAKE_C_IDENTIFIER "${module}_${data_name}" symbol)
    set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded/${symbol}.cc)
    add_custom_command(
      OUTPUT ${output}
      COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output}
              -DSYMBOL=${symbol} -DSOURCE_ROOT=${PROJECT_SOURCE_DIR}
              -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
      DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
      COMMENT "embed data/${module}/${data_name}")
    list(APPEND module_embedded ${output})
  endforeach()
  if(module_sources)
    add_library(railstab_${module} STATIC ${module_sources} ${module_embedded})
    target_include_directories(railstab_${module} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(railstab_${module} PUBLIC Eigen3::Eigen fmt::fmt)
  else()
    add_library(railstab_${module} INTERFACE)
  endif()
endforeach()

# The simulation library: one folder per domain, no protobuf, no gRPC.
set(RAILSTAB_LIB_DOMAINS core model track control solve analysis optimise vehicle)
set(RAILSTAB_LIB_SOURCES)
foreach(domain ${RAILSTAB_LIB_DOMAINS})
  file(GLOB domain_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${domain}/*.cc)
  list(APPEND RAILSTAB_LIB_SOURCES ${domain_sources})
endforeach()

# Presets are data (data/presets/), embedded as generated sources so the
# library needs no file at run time.
set(RAILSTAB_EMBED_DIR ${CMAKE_CURRENT_BINARY_DIR}/embedded)
foreach(entry bogie/paper bogie/kalker_70kN vehicle/cheng_full vehicle/physical vehicle/conical)
  string(REPLACE "/" ";" parts ${entry})
  list(GET parts 0 kind)
  list(GET parts 1 preset)
  set(input ${PROJECT_SOURCE_DIR}/data/presets/${entry}.csv)
  set(output ${RAILSTAB_EMBED_DIR}/${kind}_preset_${preset}.cc)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output}
            -DSYMBOL=${kind}_preset_${preset} -DSOURCE_ROOT=${PROJECT_SOURCE_DIR}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "embed data/presets/${entry}.csv")
  list(APPEND RAILSTAB_PRESET_SOURCES ${output})
endforeach()
# Plain text constants, shared by the library and the fuzz build.
add_library(railstab_presets STATIC ${RAILSTAB_PRESET_SOURCES})

add_library(railstab_lib STATIC ${RAILSTAB_LIB_SOURCES})
# The batched objective kernel (solve/objective_batch.h): both builds at -O3
# (the lane loops vectorise), one of them with AVX2, chosen at run time. No
# FMA: contraction stays off, so both give the same bits.
# The same for the spectral objectives' sum (optimise/spectral_kernel.h) and
# the stability screen's grid pass (optimise/screen_kernel.h).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/solve/objective_batch_portable.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/optimise/spectral_kernel_portable.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/optimise/screen_kernel_portable.cc
  PROPERTIES COMPILE_OPTIONS "-O3")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/solve/objective_batch_avx2.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/optimise/spectral_kernel_avx2.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/optimise/screen_kernel_avx2.cc
    PROPERTIES COMPILE_OPTIONS "-O3;-mavx2")
endif()
target_include_directories(railstab_lib PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(railstab_lib
  PUBLIC railstab_contact railstab_indices
         Eigen3::Eigen SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
         spdlog::spdlog fmt::fmt Threads::Threads Pagmo::pagmo TBB::tbb lapacke
  PRIVATE railstab_presets)

# The job machinery: runner, store, events, the JobKind interface. Knows the
# API's messages, not the conversion of them nor any kind.
file(GLOB RAILSTAB_RUNNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runner/*.cc)
add_library(railstab_runner STATIC ${RAILSTAB_RUNNER_SOURCES})
target_link_libraries(railstab_runner
  PUBLIC railstab_lib railstab_proto SQLite::SQLite3 spdlog::spdlog fmt::fmt)

# The one protobuf <-> library conversion layer (and the result file formats).
file(GLOB RAILSTAB_ADAPTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/adapter/*.cc)
add_library(railstab_adapter STATIC ${RAILSTAB_ADAPTER_SOURCES})
# railstab_hil: the delay identification spec converts into the emulated
# record's setup, validated there.
target_link_libraries(railstab_adapter PUBLIC railstab_lib railstab_hil railstab_proto fmt::fmt)

# The job kinds: convert, run the library, write results.
file(GLOB RAILSTAB_KINDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kinds/*.cc)
add_library(railstab_kinds STATIC ${RAILSTAB_KINDS_SOURCES})
# railstab_hil: the delay identification job generates its test signals on
# the emulated actuator.
target_link_libraries(railstab_kinds PUBLIC railstab_adapter railstab_runner railstab_hil railstab_lib)

# Hardware in the loop (src/hil/, docs/hil.md). The RSHL protocol (wire,
# codec, receiver rules, the slave and master state machines) is header-only
# and needs only the standard library and Boost.CRC: it is the core of the
# adapter SDK (src/hil/sdk/), which an adapter builds against alone. The
# compiled part (the emulated actuator, the actuator links) uses the
# library's actuator block. No protobuf, no gRPC.
add_library(railstab_adapter_sdk INTERFACE)
target_include_directories(railstab_adapter_sdk INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(railstab_adapter_sdk INTERFACE Boost::headers)
file(GLOB RAILSTAB_HIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hil/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/hil/session/*.cc)
add_library(railstab_hil STATIC ${RAILSTAB_HIL_SOURCES})
target_link_libraries(railstab_hil PUBLIC railstab_adapter_sdk railstab_lib)
