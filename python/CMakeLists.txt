# Python bindings, built against Debian's /usr/bin/python3 (see CMakePresets.json).
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_hemline bindings.cpp bind_policy.cpp bind_sim.cpp bind_detect.cpp bind_head.cpp)
target_link_libraries(_hemline PRIVATE hemline::io hemline::filter hemline::model hemline::policy hemline::sim
                                       hemline::detect hemline::head hemline::task)
target_compile_definitions(_hemline PRIVATE HEMLINE_VERSION="${PROJECT_VERSION}")
hemline_target_warnings(_hemline)

# The importable package lives in <build>/python/hemline: the extension plus the pure-Python files.
set(pkg_dir ${CMAKE_BINARY_DIR}/python/hemline)
set_target_properties(_hemline PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${pkg_dir})
file(GLOB py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hemline/*.py)
foreach(f ${py_files})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${pkg_dir}/${n} COPYONLY)
endforeach()

set(HEMLINE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Install directory of the hemline Python package, relative to the prefix")
install(TARGETS _hemline LIBRARY DESTINATION ${HEMLINE_PYTHON_INSTALL_DIR}/hemline)
install(FILES ${py_files} DESTINATION ${HEMLINE_PYTHON_INSTALL_DIR}/hemline)

if(HEMLINE_BUILD_TESTS)
  add_test(NAME python_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(test_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HEMLINE_CLI=$<TARGET_FILE:hemline>;HEMLINE_DEFAULT_SHARED_DATA=${HEMLINE_DEFAULT_SHARED_DATA}")
  set_tests_properties(python_tests PROPERTIES LABELS python ENVIRONMENT "${test_env}")
  # Hostile input (tests/hostile): every case crashed, hung or lied before it was fixed.
  add_test(NAME hostile_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/hostile)
  set_tests_properties(hostile_tests PROPERTIES LABELS "hostile" ENVIRONMENT "${test_env}")
  # The Python views' lifetime tests under valgrind: an invalid read or write fails them.
  find_program(VALGRIND valgrind)
  if(VALGRIND)
    add_test(NAME python_lifetime_valgrind
             COMMAND ${VALGRIND} --error-exitcode=9 --leak-check=no -q
                     --suppressions=${PROJECT_SOURCE_DIR}/tests/hostile/valgrind.supp
                     ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_lifetime.py)
    set_tests_properties(python_lifetime_valgrind PROPERTIES
      LABELS "python;hostile;slow" ENVIRONMENT "${test_env};PYTHONMALLOC=malloc" TIMEOUT 600)
  else()
    message(WARNING "valgrind not found: the Python lifetime tests run without it")
  endif()
endif()
