# The Python extension module envlight._envlight (nanobind), built by `pip install .` through
# scikit-build-core (pyproject.toml), which installs it into the envlight package folder
# together with its type stubs, generated from the built module by nanobind's stubgen.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

file(GLOB ENVLIGHT_PY_SOURCES CONFIGURE_DEPENDS src/*.cpp)
nanobind_add_module(_envlight NB_STATIC ${ENVLIGHT_PY_SOURCES})
# nanobind's headers shadow names and use extensions: those two warnings off for the bindings.
target_compile_options(_envlight PRIVATE ${ENVLIGHT_WARNINGS} -Wno-shadow -Wno-pedantic)
target_link_libraries(_envlight PRIVATE envlight_core)

# The package is staged in the build folder (module + __init__.py) so that stubgen can import
# envlight._envlight as users do; the stubs carry the signatures and docstrings of docs.h.
set(ENVLIGHT_PY_STAGE ${CMAKE_CURRENT_BINARY_DIR}/stage)
set_target_properties(_envlight PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ENVLIGHT_PY_STAGE}/envlight)
configure_file(envlight/__init__.py ${ENVLIGHT_PY_STAGE}/envlight/__init__.py COPYONLY)
nanobind_add_stub(_envlight_stub
  MODULE envlight._envlight
  OUTPUT ${ENVLIGHT_PY_STAGE}/envlight/_envlight.pyi
  PYTHON_PATH ${ENVLIGHT_PY_STAGE}
  DEPENDS _envlight)

install(TARGETS _envlight LIBRARY DESTINATION envlight)
install(FILES ${ENVLIGHT_PY_STAGE}/envlight/_envlight.pyi DESTINATION envlight)
