# The Python client package `railstab` (client/python/railstab/) with its
# generated railstab.v1 modules, assembled in <build>/python so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import railstab"
# works after the normal build. The stubs are generated here from proto/ by
# generate_stubs.py (the system protoc with grpc_python_plugin) and never
# committed. Debian's interpreter is used explicitly: a python3 on PATH (e.g.
# pyenv's) may lack grpc.
set(RAILSTAB_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with grpcio and protobuf (Debian's)")
option(RAILSTAB_PYTHON_CLIENT "Assemble the Python client in <build>/python" ON)
if(NOT RAILSTAB_PYTHON_CLIENT)
  return()
endif()
find_program(RAILSTAB_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(NOT RAILSTAB_GRPC_PYTHON_PLUGIN)
  message(WARNING "grpc_python_plugin not found (Debian: protobuf-compiler-grpc): "
                  "the Python client's stubs fall back to grpc_tools, which needs protoc >= 3.15")
  set(RAILSTAB_GRPC_PYTHON_PLUGIN "")
endif()

set(PY_OUT ${PROJECT_BINARY_DIR}/python)
set(PY_SRC ${CMAKE_CURRENT_SOURCE_DIR}/railstab)
file(GLOB RAILSTAB_PY_SOURCES CONFIGURE_DEPENDS ${PY_SRC}/*.py ${PY_SRC}/py.typed)
file(GLOB RAILSTAB_PY_PROTOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/proto/railstab/v1/*.proto)

set(PY_STUBS)
foreach(name spec result job_service)
  list(APPEND PY_STUBS ${PY_OUT}/railstab/v1/${name}_pb2.py ${PY_OUT}/railstab/v1/${name}_pb2_grpc.py)
endforeach()
add_custom_command(
  OUTPUT ${PY_STUBS} ${PY_OUT}/railstab/v1/__init__.py
  COMMAND ${RAILSTAB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py
    --proto-dir ${PROJECT_SOURCE_DIR}/proto --out ${PY_OUT}
    --protoc $<TARGET_FILE:protobuf::protoc> --plugin "${RAILSTAB_GRPC_PYTHON_PLUGIN}"
  DEPENDS ${RAILSTAB_PY_PROTOS} ${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py protobuf::protoc
  COMMENT "Python stubs of proto/railstab/v1 into ${PY_OUT}")

set(PY_COPIES)
foreach(src ${RAILSTAB_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(
    OUTPUT ${PY_OUT}/railstab/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${PY_OUT}/railstab/${name}
    DEPENDS ${src}
    COMMENT "railstab/${name} into ${PY_OUT}")
  list(APPEND PY_COPIES ${PY_OUT}/railstab/${name})
endforeach()

add_custom_target(railstab_python ALL DEPENDS ${PY_STUBS} ${PY_COPIES})
