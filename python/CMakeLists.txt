# The Python module `ffd` (pybind11 2.10 and NumPy from Debian; README "Python"): stacks, the map, its inverse and
# Jacobian on NumPy arrays, the certificate and the other reports as dicts (the ffd_report library the program
# prints them with), solids, warping and the lattice edits. Built by the normal build when pybind11 is found;
# the module lands in build/python/ (PYTHONPATH=build/python) and installs into FFD_PYTHON_INSTALL_DIR.
#   src/module.cpp   the module: exceptions, the free functions' registration
#   src/arrays.*     NumPy argument checks (shape, dtype, contiguity) and results
#   src/stack.cpp    ffd.Stack: files, building and editing, map / inverse / jacobian, certify
#   src/solids.cpp   mass_properties, classify, warp, lattice_fit, drag, preserve_volume
# An instrumented build (sanitizers, fuzzing) has no module: its libraries cannot be loaded into an uninstrumented
# interpreter.
option(FFD_REQUIRE_PYTHON "Fail the configuration when the Python module cannot be built" OFF)
if(FFD_SANITIZE OR FFD_FUZZ OR FFD_TSAN)
  return()
endif()

# Debian's interpreter: the one python3-numpy is installed for and the one FreeCAD embeds (a python3 earlier on
# PATH, e.g. a pyenv shim, would give a module that imports into neither).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  # scripts/setup.sh asks for the module, so CI cannot pass without building and testing it.
  if(FFD_REQUIRE_PYTHON)
    message(FATAL_ERROR "FFD_REQUIRE_PYTHON: pybind11 2.10 or the Python 3 headers not found (install pybind11-dev "
                        "python3-pybind11 python3-numpy python3-dev)")
  endif()
  message(STATUS "ffd: no Python module (install pybind11-dev python3-pybind11 python3-numpy python3-dev: scripts/setup.sh)")
  return()
endif()

pybind11_add_module(ffd_python MODULE
  src/module.cpp
  src/arrays.cpp
  src/stack.cpp
  src/solids.cpp
)
set_target_properties(ffd_python PROPERTIES OUTPUT_NAME ffd LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ffd_python PRIVATE ffd_report ffd_io ffd_solids TBB::tbb)
target_compile_definitions(ffd_python PRIVATE FFD_VERSION="${PROJECT_VERSION}")
set(FFD_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "Where the built module is (tests set PYTHONPATH to it)")
set(FFD_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The interpreter the module is built for")

# Debian's layout for a local install: <prefix>/lib/python3.X/dist-packages is on sys.path for /usr/local.
set(FFD_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python module (relative to the prefix, or absolute)")
install(TARGETS ffd_python LIBRARY DESTINATION ${FFD_PYTHON_INSTALL_DIR})
