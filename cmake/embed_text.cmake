# Turns a text file into a C++ source that holds it as a NUL-terminated
# char array, so the library needs no file path at run time.
#   cmake -DINPUT=<file> -DOUTPUT=<file.cc> -DSYMBOL=<name> -P embed_text.cmake
# defines `extern const char railstab::embedded::<SYMBOL>[]`.
file(READ "${INPUT}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
file(RELATIVE_PATH rel "${SOURCE_ROOT}" "${INPUT}")
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${rel} by cmake/embed_text.cmake: edit the data file.\n"
  "namespace railstab::embedded {\n"
  "extern const char ${SYMBOL}[];\n"
  "const char ${SYMBOL}[] = {\n  ${bytes}'\\0'};\n"
  "}  // namespace railstab::embedded\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
