# The FPGAs `carmen hwmodel` checks a system against (docs/configuration.md, "Device file"), and
# the off-chip memories it compares a weight stream with. Counts are the vendors' datasheet
# numbers for the whole device:
#   iCE40 UltraPlus: Lattice FPGA-DS-02008 (iCE40 UltraPlus Family Data Sheet), table 1.1:
#     UP5K 5,280 LUT4 logic cells, 8 sysDSP (16 x 16 MAC), 4 SPRAM of 256 kbit (16K x 16),
#     30 EBR of 4 kbit (sysMEM).
#   Xilinx 7 series: DS180 (7 Series FPGAs Data Sheet: Overview), tables 3 (Artix-7),
#     7 (Kintex-7) and 9 (Virtex-7): LUTs = 4 per slice, CLB flip-flops, DSP48E1 slices,
#     36 kbit block RAMs (each one RAMB36E1 or two RAMB18E1).
# Off chip: one 64-bit DDR4-3200 channel (JEDEC JESD79-4: 3200 MT/s x 64 bits), and the HBM2
# of a Virtex UltraScale+ HBM part (Xilinx DS963, Alveo U280: 460 GB/s), not a 7-series part,
# the larg