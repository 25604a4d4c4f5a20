# The README's shell examples work as written.
cli_test(readme.examples RC 0
  CMD "sh ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.sh ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/examples"
  STDOUT "readme ok: [0-9]+ blocks\n$")
