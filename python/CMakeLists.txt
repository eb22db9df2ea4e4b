# The Python module `clunk` (pybind11): native core clunk._clunk plus the pure-Python package python/clunk/,
# assembled in ${CMAKE_BINARY_DIR}/python/clunk so that PYTHONPATH=build/python imports it.
# Debian's python3 (not a pyenv or virtualenv one on PATH) and Debian's pybind11 (python3-pybind11 /
# pybind11-dev); scripts/install-deps.sh installs both, with numpy, pandas, distributed and pytest.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python that builds and tests the clunk module")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

set_target_properties(clunk PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into a shared module

set(CLUNK_PY_DIR ${CMAKE_BINARY_DIR}/python/clunk)
pybind11_add_module(clunk_python src/module.cpp)
set_target_properties(clunk_python PROPERTIES OUTPUT_NAME _clunk LIBRARY_OUTPUT_DIRECTORY ${CLUNK_PY_DIR})
target_link_libraries(clunk_python PRIVATE clunk::clunk)
clunk_warnings(clunk_python)

# the package's sources, its stubs (*.pyi) and the py.typed marker (PEP 561) that tells type checkers to read them
file(GLOB CLUNK_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/clunk/*.py ${CMAKE_CURRENT_SOURCE_DIR}/clunk/*.pyi
     ${CMAKE_CURRENT_SOURCE_DIR}/clunk/py.typed)
set(CLUNK_PY_COPIES)
foreach(src ${CLUNK_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${CLUNK_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${CLUNK_PY_DIR}/${name}
                     DEPENDS ${src} COMMENT "python/clunk/${name}")
  list(APPEND CLUNK_PY_COPIES ${CLUNK_PY_DIR}/${name})
endforeach()
add_custom_target(clunk_python_package ALL DEPENDS ${CLUNK_PY_COPIES})
add_dependencies(clunk_python clunk_python_package)

if(BUILD_TESTING)
  # pytest exits 5 when it collected no test: that is a failure here, never a silent pass.
  add_test(NAME python
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python CLUNK_CLI=$<TARGET_FILE:clunk_cli>
                   CLUNK_SOURCE_DIR=${PROJECT_SOURCE_DIR} PYTHONDONTWRITEBYTECODE=1
                   ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python PROPERTIES TIMEOUT 600 LABELS python)
  # The checked-in stubs (clunk/*.pyi) against the built module: mypy's stubtest (Debian's python3-mypy)
  # compares every name, signature (argument names, kinds, defaults) and property of the stubs with the
  # module as it imports; stubtest-allowlist.txt holds only pybind11's artefacts, each with its reason.
  add_test(NAME python_stubs
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python MYPYPATH=${CMAKE_BINARY_DIR}/python
                   MYPY_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/mypy_cache PYTHONDONTWRITEBYTECODE=1
                   ${Python3_EXECUTABLE} -m mypy.stubtest --mypy-config-file ${CMAKE_CURRENT_SOURCE_DIR}/stubtest.ini
                   --allowlist ${CMAKE_CURRENT_SOURCE_DIR}/stubtest-allowlist.txt clunk
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_stubs PROPERTIES TIMEOUT 300 LABELS python)
endif()
