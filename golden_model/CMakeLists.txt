# golden_model/: physics simulation (sim/), later reconstructors (recon/) and the quantiser (quant/).
add_subdirectory(sim)
