# `kobito demo` end to end (label render: needs a display, scripts/test provides Xvfb): the whole
# pipeline runs, the screenshot has the camera's size, the state log has a line per tick.
# Variables: KOBITO, OUT (a scratch folder).
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${KOBITO} demo --headless --seconds 4 --screenshot ${OUT}/last.png --out ${OUT}/state.jsonl
                        --record ${OUT}/demo.ktt
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "kobito demo exited ${rc}:\n${out}\n${err}")
endif()
if(NOT out MATCHES "demo: 120 frames, 4.0 s simulated")
  message(FATAL_ERROR "unexpected summary:\n${out}")
endif()
# PNG: the IHDR chunk holds the width and height as big-endian 32-bit numbers at bytes 16..23.
file(READ ${OUT}/last.png ihdr OFFSET 16 LIMIT 8 HEX)
if(NOT ihdr STREQUAL "00000500000002d0")
  message(FATAL_ERROR "screenshot is not 1280x720 (IHDR size bytes ${ihdr})")
endif()
file(STRINGS ${OUT}/state.jsonl lines)
list(LENGTH lines n)
# The world ticks at 60 Hz up to the last frame's stamp, 119/30 s: 239 ticks after the header.
if(NOT n EQUAL 240)
  message(FATAL_ERROR "state log has ${n} lines, expected a header and 239 ticks")
endif()
list(GET lines 239 last)
if(NOT last MATCHES "\"kobitos\":\\[{\"id\":0,.*\"set\":\"[a-z_0-9]+\",\"k\":\\[.*{\"id\":2,")
  message(FATAL_ERROR "last state line lacks three animated Kobitos: ${last}")
endif()
# Replaying what the demo recorded reproduces its state log byte for byte.
execute_process(COMMAND ${KOBITO} replay ${OUT}/demo.ktt --headless --out ${OUT}/replay RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "kobito replay exited ${rc}:\n${out}\n${err}")
endif()
file(SHA256 ${OUT}/state.jsonl live)
file(SHA256 ${OUT}/replay/state.jsonl replayed)
if(NOT live STREQUAL replayed)
  message(FATAL_ERROR "the replayed state log differs from the live one")
endif()
