# Turns a text file into a C++ header defining kEmbeddedDefaultConfig (a raw string literal).
file(READ ${INPUT} CONTENT)
file(WRITE ${OUTPUT}.tmp
  "// Generated from ${INPUT}; do not edit.\n#pragma once\n"
  "inline constexpr char kEmbeddedDefaultConfig[] = R\"carmen_yaml(${CONTENT})carmen_yaml\";\n")
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
