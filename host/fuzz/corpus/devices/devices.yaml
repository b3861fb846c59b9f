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
# the largest stream an FPGA board offers.
devices:
  - name: up5k
    part: iCE40UP5K (SG48)
    family: ice40
    logic_cells: 5280
    dsp: 8
    spram: 4
    ebr: 30
  - name: xc7a35t
    part: XC7A35T
    family: xc7
    luts: 20800
    flip_flops: 41600
    dsp: 90
    ramb36: 50
  - name: xc7a100t
    part: XC7A100T
    family: xc7
    luts: 63400
    flip_flops: 126800
    dsp: 240
    ramb36: 135
  - name: xc7a200t
    part: XC7A200T
    family: xc7
    luts: 134600
    flip_flops: 269200
    dsp: 740
    ramb36: 365
  - name: xc7k325t
    part: XC7K325T
    family: xc7
    luts: 203800
    flip_flops: 407600
    dsp: 840
    ramb36: 445
  - name: xc7vx690t
    part: XC7VX690T
    family: xc7
    luts: 433200
    flip_flops: 866400
    dsp: 3600
    ramb36: 1470
offchip:
  - name: DDR4-3200 x64
    gbit_per_s: 204.8
  - name: HBM2 (U280)
    gbit_per_s: 3680
