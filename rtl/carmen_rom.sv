// carmen_rom: a synchronous-read ROM (one block RAM on an FPGA) initialised from a $readmemh
// image: hex words, one a line, `//` comment lines allowed (the `.mem` images of
// `carmen quantize`). The read word appears the cycle after the request and holds until the next.
module carmen_rom #(
  /// bits per word
  parameter int unsigned Width     = 8,
  /// words
  parameter int unsigned Depth     = 2,
  /// $readmemh image of Depth words
  parameter string       ImageFile = ""
) (
  input  logic                                      clk_i,
  /// read request: data_o <= mem[addr_i] at the next edge
  input  logic                                      req_i,
  input  logic [carmen_pkg::index_width(Depth)-1:0] addr_i,
  output logic [Width-1:0]                          data_o
);

  logic [Width-1:0] mem [Depth];

  initial begin
    if (ImageFile == "") begin
      $fatal(1, "carmen_rom: no image file");
    end
    $readmemh(ImageFile, mem);
  end

  always_ff @(posedge clk_i) begin
    if (req_i) begin
      data_o <= mem[addr_i];
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  always_ff @(posedge clk_i) begin
    if (req_i) begin
      assert (32'(addr_i) < Depth)
      else $error("carmen_rom %s: read of word %0d of %0d", ImageFile, addr_i, Depth);
    end
  end
`endif

endmodule
