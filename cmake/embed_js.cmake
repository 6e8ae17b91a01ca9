# Writes the C++ source that holds a JavaScript file as one string:
#   cmake -DIN=bundle.js -DOUT=file.cpp -DNAME=kViewerJs -P cmake/embed_js.cmake
# (report.html's viewer, built by esbuild; see CMakeLists.txt). Refuses a
# script that would end the raw string or the <script> element early.
file(READ "${IN}" js)
string(TOLOWER "${js}" lower)
string(FIND "${lower}" "</script" end_tag)
string(FIND "${js}" ")velum_js\"" end_raw)
if(NOT end_tag EQUAL -1 OR NOT end_raw EQUAL -1)
  message(FATAL_ERROR "${IN} contains '</script' or ')velum_js\"': it cannot be embedded as it is")
endif()
file(WRITE "${OUT}.tmp"
  "// Generated from ${IN} by cmake/embed_js.cmake: do not edit.\n"
  "#include \"velum/report/html_viewer.hpp\"\n\n"
  "namespace velum::report_detail {\n\n"
  "const char* const ${NAME} = R\"velum_js(${js})velum_js\";\n\n"
  "}  // namespace velum::report_detail\n")
file(RENAME "${OUT}.tmp" "${OUT}")
