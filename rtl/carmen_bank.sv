// carmen_bank: a memory bank (one block RAM on an FPGA): synchronous read, initialised from a
// $readmemh image (hex words, one a line, `//` comment lines allowed: the `.mem` images of
// `carmen quantize`), and rewritable word by word through the core's weight-load port. The read
// word appears the cycle after the request and holds until the next.
module carmen_bank #(
  /// bits per word
  parameter int unsigned Width     = 8,
  /// words
  parameter int unsigned Depth     = 2,
  /// $readmemh image of Depth words
  parameter              ImageFile = "",
  // Derived (not to be overridden)
  localparam int unsigned AddrWidth = carmen_pkg::index_width(Depth)
) (
  input  logic                 clk_i,
  // Read port: data_o <= mem[addr_i] at the next edge
  input  logic                 req_i,
  input  logic [AddrWidth-1:0] addr_i,
  output logic [Width-1:0]     data_o,
  // Write port (the weight-load port)
  input  logic                 we_i,
  input  logic [AddrWidth-1:0] waddr_i,
  input  logic [Width-1:0]     wdata_i
);

  (* no_rw_check *) logic [Width-1:0] mem [Depth];

  initial begin
`ifndef SYNTHESIS
    if (ImageFile == "") begin
      $fatal(1, "carmen_bank: no image file");
    end
`endif
    $readmemh(ImageFile, mem);
  end

  // The read, then the write, blocking: the read takes the word as it was before this edge,
  // as with a non-blocking write (Yosys builds the same memory from either), and a simulator
  // writes the word in place instead of through a delayed-write shadow that it checks every
  // cycle (Verilator: about 30% of the 54-lane core's simulation time). mem is read nowhere else.
  always_ff @(posedge clk_i) begin
    if (req_i) begin
      data_o <= mem[addr_i];
    end
    if (we_i) begin
      /* verilator lint_off BLKSEQ */
      mem[waddr_i] = wdata_i;
      /* verilator lint_on BLKSEQ */
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  always_ff @(posedge clk_i) begin
    if (req_i) begin
      assert (32'(addr_i) < Depth)
      else $error("carmen_bank %s: read of word %0d of %0d", ImageFile, addr_i, Depth);
    end
    if (we_i) begin
      assert (32'(waddr_i) < Depth)
      else $error("carmen_bank %s: write of word %0d of %0d", ImageFile, waddr_i, Depth);
      assert (!req_i || addr_i != waddr_i)
      else $error("carmen_bank %s: word %0d read and written at once", ImageFile, addr_i);
    end
  end
`endif

endmodule
