# Writes OUT, a C++ source defining the viewer's page (index.html with the
# CSS and script put in place) as waggle::view::kPageHtml. Run by the build
# whenever a file of src/view/page/ changes: `waggle view` needs no files at
# run time.
file(READ ${PAGE_DIR}/index.html html)
file(READ ${PAGE_DIR}/viewer.css css)
file(READ ${PAGE_DIR}/viewer.js js)
string(REPLACE "/*WAGGLE_CSS*/" "${css}" html "${html}")
string(REPLACE "/*WAGGLE_JS*/" "${js}" html "${html}")
string(FIND "${html}" ")WGLPAGE\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "the viewer's page holds the raw-string delimiter )WGLPAGE\"")
endif()
# Raw string literals are split into pieces well under compilers' limits.
string(LENGTH "${html}" n)
set(pieces "")
set(at 0)
while(at LESS n)
  string(SUBSTRING "${html}" ${at} 8000 piece)
  string(APPEND pieces "    R\"WGLPAGE(${piece})WGLPAGE\"\n")
  math(EXPR at "${at} + 8000")
endwhile()
file(WRITE ${OUT}.tmp "// Generated from src/view/page/ by src/view/embed.cmake; do not edit.\n#include \"view/page.h\"\n\nnamespace waggle::view {\n\nconst std::string_view kPageHtml =\n${pieces};\n\n}  // namespace waggle::view\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
