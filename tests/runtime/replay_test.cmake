# `kobito replay` of the committed track tests/data/replay/demo_10s.ktt (recorded with
# `kobito demo --seconds 10 --record`): two replays give the same bytes, the state log matches its
# golden hash, summary.json its figures. After a deliberate change to sim, animation or tracking,
# regenerate: kobito replay tests/data/replay/demo_10s.ktt --headless --out /tmp/r && sha256sum /tmp/r/state.jsonl
# Variables: KOBITO, TRACK, GOLDEN (file with the expected SHA-256), OUT.
file(REMOVE_RECURSE ${OUT})
foreach(run a b)
  execute_process(COMMAND ${KOBITO} replay ${TRACK} --headless --out ${OUT}/${run} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "kobito replay exited ${rc}:\n${out}\n${err}")
  endif()
  file(SHA256 ${OUT}/${run}/state.jsonl hash_${run})
endforeach()
if(NOT hash_a STREQUAL hash_b)
  message(FATAL_ERROR "two replays of one track gave different state logs")
endif()
file(STRINGS ${GOLDEN} golden LIMIT_COUNT 1)
if(NOT hash_a STREQUAL golden)
  message(FATAL_ERROR "state log SHA-256 ${hash_a}, golden ${golden} (see this file's header)")
endif()
file(READ ${OUT}/a/summary.json summary)
foreach(expect "\"frames\": 300" "\"duration_s\": 9.967" "\"ticks\": 599")
  string(FIND "${summary}" "${expect}" at)
  if(at LESS 0)
    message(FATAL_ERROR "summary.json lacks ${expect}:\n${summary}")
  endif()
endforeach()
