# The Python extension module envlight._envlight (nanobind), built by `pip install .` through
# scikit-build-core (pyproject.toml), which installs it into the envlight package folder.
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
install(TARGETS _envlight LIBRARY DESTINATION envlight)
