# The YADE-facing engine: Boost.Python module gcd._gcd, and the gcd Python package around it, laid out in
# ${CMAKE_BINARY_DIR}/py so that PYTHONPATH=build/py makes `import gcd` work.
find_package(Boost REQUIRED COMPONENTS python${Python3_VERSION_MAJOR}${Python3_VERSION_MINOR})

set(GCD_PY_DIR ${CMAKE_BINARY_DIR}/py/gcd)
Python3_add_library(gcd_python MODULE GcdModule.cpp EngineSettings.cpp YadeStepper.cpp)
set_target_properties(gcd_python PROPERTIES OUTPUT_NAME _gcd LIBRARY_OUTPUT_DIRECTORY ${GCD_PY_DIR})
target_link_libraries(gcd_python PRIVATE gcd_core Boost::python${Python3_VERSION_MAJOR}${Python3_VERSION_MINOR})
# The module's calls bind to its own functions: the Eigen (and other template) instances it exports as weak
# symbols would otherwise resolve, in a YADE process, to the copies in YADE's libraries loaded before it
# (perf showed gcd's triangular solves running in libpkg_pfv.so), compiled in YADE's build.
target_link_options(gcd_python PRIVATE -Wl,-Bsymbolic-functions)

file(GLOB GCD_PY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/py/gcd/*.py)
set(GCD_PY_COPIES)
foreach(src ${GCD_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${GCD_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${GCD_PY_DIR}/${name}
                     DEPENDS ${src})
  list(APPEND GCD_PY_COPIES ${GCD_PY_DIR}/${name})
endforeach()
add_custom_target(gcd_python_sources ALL DEPENDS ${GCD_PY_COPIES})

# Where this interpreter (the one yade-double runs) looks for site packages: its own platlib for the
# default prefix (/usr/local/lib/python3.X/dist-packages on Debian), prefix/lib/python3.X/site-packages else.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
  set(GCD_SITE_QUERY "import sysconfig; print(sysconfig.get_path('platlib'))")
else()
  set(GCD_SITE_QUERY "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '${CMAKE_INSTALL_PREFIX}', 'platbase': '${CMAKE_INSTALL_PREFIX}'}))")
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "${GCD_SITE_QUERY}"
                OUTPUT_VARIABLE GCD_DEFAULT_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
set(GCD_PYTHON_INSTALL_DIR ${GCD_DEFAULT_PYTHON_INSTALL_DIR} CACHE PATH "Where cmake --install puts the gcd package")
install(TARGETS gcd_python LIBRARY DESTINATION ${GCD_PYTHON_INSTALL_DIR}/gcd)
install(FILES ${GCD_PY_SOURCES} DESTINATION ${GCD_PYTHON_INSTALL_DIR}/gcd)
