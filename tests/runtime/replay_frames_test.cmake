# `kobito replay --headless --frames-every N` (label render: the frames are drawn by a hidden
# Kobito Window): every N-th frame of the committed track as a PNG of the camera's size, and the
# state log still matches its golden hash. Variables: KOBITO, TRACK (300 frames), GOLDEN, OUT.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${KOBITO} replay ${TRACK} --headless --frames-every 100 --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "kobito replay exited ${rc}:\n${out}\n${err}")
endif()
file(GLOB pngs ${OUT}/frames/*.png)
list(LENGTH pngs n)
if(NOT n EQUAL 3)
  message(FATAL_ERROR "expected 3 PNGs (frames 0, 100, 200) in ${OUT}/frames, found ${n}: ${pngs}")
endif()
foreach(png ${pngs})
  # PNG: the IHDR chunk holds the width and height as big-endian 32-bit numbers at bytes 16..23.
  file(READ ${png} ihdr OFFSET 16 LIMIT 8 HEX)
  if(NOT ihdr STREQUAL "00000500000002d0")
    message(FATAL_ERROR "${png} is not 1280x720 (IHDR size bytes ${ihdr})")
  endif()
endforeach()
file(SHA256 ${OUT}/state.jsonl hash)
file(STRINGS ${GOLDEN} golden LIMIT_COUNT 1)
if(NOT hash STREQUAL golden)
  message(FATAL_ERROR "drawing changed the state log: SHA-256 ${hash}, golden ${golden}")
endif()
