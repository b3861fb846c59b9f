# golden_model/: physics simulation (sim/), reconstructors (recon/), quantiser and integer
# reference (quant/).
add_subdirectory(sim)
add_subdirectory(recon)
add_subdirectory(quant)
