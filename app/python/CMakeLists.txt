# The Python module `hwm` (docs/python.md): _hwm (pybind11, over hwm_cli) and the package's Python files,
# laid out in ${CMAKE_BINARY_DIR}/python so that `PYTHONPATH=build/python /usr/bin/python3 -c "import hwm"`
# works from the build tree, and installed by `cmake --install` into Debian's dist-packages.
# Debian's interpreter and NumPy (python3-numpy), whatever `python3` is first on PATH.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

set(HWM_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(_hwm MODULE NO_EXTRAS hwm_module.cpp)
target_link_libraries(_hwm PRIVATE hwm_cli TBB::tbb)
set_target_properties(_hwm PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HWM_PYTHON_DIR}/hwm)

set(HWM_PYTHON_FILES __init__.py __init__.pyi catalogue.py py.typed)
set(copied)
foreach(f IN LISTS HWM_PYTHON_FILES)
  add_custom_command(OUTPUT ${HWM_PYTHON_DIR}/hwm/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/hwm/${f} ${HWM_PYTHON_DIR}/hwm/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hwm/${f})
  list(APPEND copied ${HWM_PYTHON_DIR}/hwm/${f})
endforeach()
# hwm-catalogue from the build tree: the entry point with the build's package first on sys.path.
file(GENERATE OUTPUT ${HWM_PYTHON_DIR}/hwm-catalogue CONTENT
"#!/usr/bin/python3
# hwm-catalogue from the build tree (docs/catalogue.md); `cmake --install` puts the installed one on PATH.
import os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
if __name__ == \"__main__\":  # the workers' processes import this file again
    from hwm.catalogue import main
    sys.exit(main())
" FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
add_custom_target(hwm_python_files ALL DEPENDS ${copied})
add_dependencies(_hwm hwm_python_files)

# Installed: the package beside Debian's own (python3 -c "import hwm"), and hwm-catalogue on PATH.
# Debian's python3 looks in PREFIX/lib/python3.X/dist-packages (/usr/local/lib/python3.11/dist-packages).
set(HWM_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Where cmake --install puts the hwm package")
install(TARGETS _hwm LIBRARY DESTINATION ${HWM_PYTHON_INSTALL_DIR}/hwm)
install(FILES ${copied} DESTINATION ${HWM_PYTHON_INSTALL_DIR}/hwm)
install(PROGRAMS hwm-catalogue DESTINATION ${CMAKE_INSTALL_BINDIR})
