# Copies the -G lines of a `carmen quantize` parameter file (carmen_core.vc) to the bench's
# command file, without its comment lines (what made it, the source revision), and only when
# they changed: re-quantising an unchanged network, or a new commit, re-verilates no core.
#
#   cmake -DSOURCE=<dir>/carmen_core.vc -DOUTPUT=<name>.vc -P copy_parameters.cmake
cmake_minimum_required(VERSION 3.20)
file(STRINGS "${SOURCE}" lines REGEX "^-G")
list(JOIN lines "\n" text)
set(text "// carmen_core parameters of ${SOURCE} (its -G lines)\n${text}\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE "${OUTPUT}" "${text}")
