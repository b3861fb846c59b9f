# golden_model/: physics simulation (sim/), reconstructors (recon/), later the quantiser (quant/).
add_subdirectory(sim)
add_subdirectory(recon)
