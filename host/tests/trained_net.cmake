# The test suite's trained network (ctest fixture trained_net): CARMEN trained on the reduced
# single-layer set (configs/training/reduced.yaml, 4,800 frames, 40 epochs: a few seconds) and
# quantised at the default precision on 4 lanes, the UP5K's lane count.
#
#   cmake -DCARMEN=<carmen> -DCONFIGS=<configs dir> -DOUT=<dir> -P trained_net.cmake
# writes OUT/train.ds, OUT/carmen.json and the quantised network OUT/net_l4/.
cmake_minimum_required(VERSION 3.20)

function(carmen)
  execute_process(COMMAND ${CARMEN} ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "trained_net: carmen ${ARGN} failed (${rc})")
  endif()
endfunction()

file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
carmen(simulate --config ${CONFIGS}/training/reduced.yaml --out ${OUT}/train.ds --quiet)
carmen(train --data ${OUT}/train.ds --out ${OUT}/carmen.json --epochs 40 --quiet)
carmen(quantize --weights ${OUT}/carmen.json --precision ${CONFIGS}/precision/default.yaml
       --lanes 4 --out ${OUT}/net_l4)
