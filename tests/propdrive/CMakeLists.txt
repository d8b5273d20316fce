# The prop drive (docs/prop-drive.md): protocol, safety limiter and simulated device (unit), the
# driver against the simulated device (integration), a real device (hardware), the frame decoder
# (fuzz).
kobito_test(propdrive_tests LABEL unit
  SOURCES protocol_test.cpp limits_test.cpp sim_device_test.cpp
  LIBS kobito::propdrive)
kobito_test(propdrive_driver_tests LABEL integration SOURCES drive_test.cpp
  LIBS kobito::propdrive)
kobito_test(propdrive_hardware_tests LABEL hardware SOURCES drive_hardware_test.cpp
  LIBS kobito::propdrive)
kobito_fuzz(protocol_fuzz SOURCES protocol_fuzz.cpp LIBS kobito::propdrive
  CORPUS ${PROJECT_SOURCE_DIR}/tests/data/propdrive/frame_corpus)
