// carmen_spram: weight memory in one Lattice iCE40 UltraPlus single-port RAM
// (SB_SPRAM256KA, 16,384 words of 16 bits), behind the same read contract as carmen_bank: the
// word read appears the cycle after the request and holds until the next. The iCE40 bitstream
// cannot initialise SPRAM, so there is no image: the weight-load port fills it after reset.
// Single-ported: a read and a write never share a cycle (the core loads weights only while
// idle; asserted). Yosys maps SB_SPRAM256KA to the hard block; Verilator simulates
// testbench/sv/SB_SPRAM256KA.sv, a behavioural model of the primitive.
module carmen_spram #(
  /// bits per word (at most 16)
  parameter int unsigned Width     = 12,
  /// words (at most 16,384)
  parameter int unsigned Depth     = 16384,
  // Derived (not to be overridden)
  localparam int unsigned AddrWidth = carmen_pkg::index_width(Depth)
) (
  input  logic                 clk_i,
  /// read: data_o <= mem[addr_i] at the next edge
  input  logic                 req_i,
  /// write: the nibbles n of wdata_i with mask_i[n] set go into mem[addr_i] at the next edge
  input  logic                 we_i,
  input  logic [3:0]           mask_i,
  input  logic [AddrWidth-1:0] addr_i,
  input  logic [Width-1:0]     wdata_i,
  output logic [Width-1:0]     data_o
);

  logic [15:0] rdata;

  SB_SPRAM256KA u_spram (
    .ADDRESS   (14'(addr_i)),
    .DATAIN    (16'(wdata_i)),
    .MASKWREN  (mask_i),
    .WREN      (we_i),
    .CHIPSELECT(req_i || we_i),
    .CLOCK     (clk_i),
    .STANDBY   (1'b0),
    .SLEEP     (1'b0),
    .POWEROFF  (1'b1),  // active low: powered
    .DATAOUT   (rdata)
  );

  assign data_o = rdata[Width-1:0];

  // Unused by design: the RAM word's bits above Width.
  logic unused_bits;
  assign unused_bits = ^rdata;

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  initial begin
    if (Width < 1 || Width > 16) $fatal(1, "carmen_spram: Width %0d is not in [1, 16]", Width);
    if (Depth < 1 || Depth > 16384)
      $fatal(1, "carmen_spram: Depth %0d is not in [1, 16384] (one SB_SPRAM256KA)", Depth);
  end
  always_ff @(posedge clk_i) begin
    if (req_i || we_i) begin
      assert (32'(addr_i) < Depth)
      else $error("carmen_spram: access to word %0d of %0d", addr_i, Depth);
      assert (!(req_i && we_i))
      else $error("carmen_spram: a read and a write in one cycle (single port)");
    end
  end
`endif

endmodule
