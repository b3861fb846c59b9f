# The formal proof of carmen_core's streaming handshake and buffering (scripts/formal.py; what it
# proves: docs/reliability.md, "Formal proof of the streaming handshake"): the harness
# carmen_core_props.sv on a tiny network that `carmen quantize` writes, bounded model checking
# with yosys-smtbmc and z3. Needs no Verilator. Label formal, not in the default run
# (ctest --test-dir build -L formal); one test per proof, so that -j runs them side by side. The
# reference proof (two whole cores) is too slow for a test: scripts/formal.py --only reference.
find_program(CARMEN_YOSYS yosys)
find_program(CARMEN_YOSYS_SMTBMC yosys-smtbmc)
find_program(CARMEN_Z3 z3)
if(NOT (CARMEN_YOSYS AND CARMEN_YOSYS_SMTBMC AND CARMEN_Z3))
  message(STATUS "testbench/formal: yosys, yosys-smtbmc or z3 not found, formal proof skipped")
  return()
endif()
foreach(_proof stream covers)
  add_test(NAME formal_${_proof}
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/formal.py
            --build ${PROJECT_BINARY_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/${_proof}
            --only ${_proof})
  set_tests_properties(formal_${_proof} PROPERTIES LABELS formal TIMEOUT 3600)
endforeach()
