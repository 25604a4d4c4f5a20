# The batch Makefile over a generated probe library: examples/batch/Makefile.
cli_test(batch.library RC 0
  CMD "sh ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh ${PROJECT_SOURCE_DIR}/examples/batch/Makefile"
  STDOUT "batch ok\n$")
