carmen_pkg.sv
carmen_bank.sv
carmen_spram.sv
carmen_fifo.sv
carmen_act.sv
carmen_lane.sv
carmen_adder_tree.sv
carmen_core.sv
