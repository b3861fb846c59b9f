// carmen_adder_tree: the layer-2 reduction over the lanes, a registered binary tree of
// carmen_pkg::clog2(NumInputs) levels (0 for one input: a wire). Sums are modular in Width
// bits; the accumulator proof bounds every partial sum, so they are exact. A tag (the output
// index) travels with the sum.
module carmen_adder_tree #(
  /// summands (the lanes)
  parameter int unsigned NumInputs = 8,
  /// bits of each summand and of the sum
  parameter int unsigned Width     = 22,
  /// bits travelling beside the sum
  parameter int unsigned TagWidth  = 1
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  input  logic                valid_i,
  input  logic [TagWidth-1:0] tag_i,
  /// summand n in bits [n Width +: Width]
  input  logic [NumInputs*Width-1:0] data_i,
  /// clog2(NumInputs) cycles after the inputs
  output logic                valid_o,
  output logic [TagWidth-1:0] tag_o,
  output logic [Width-1:0]    sum_o
);

  localparam int unsigned Levels = carmen_pkg::clog2(NumInputs);

  // Each node its own register (g_level[j].g_node[n].sum), not a slice of a level-wide vector:
  // a simulator then adds words, not bit fields of a wide vector.
  for (genvar j = 0; j <= Levels; j++) begin : g_level
    localparam int unsigned Nodes = carmen_pkg::tree_nodes(NumInputs, j);
    logic                valid;
    logic [TagWidth-1:0] tag;
    if (j == 0) begin : g_inputs
      assign valid = valid_i;
      assign tag   = tag_i;
    end else begin : g_adders
      always_ff @(posedge clk_i or negedge rst_ni) begin
        if (!rst_ni) begin
          valid <= 1'b0;
        end else begin
          valid <= g_level[j-1].valid;
        end
      end
      always_ff @(posedge clk_i) begin
        if (g_level[j-1].valid) begin
          tag <= g_level[j-1].tag;
        end
      end
    end
    for (genvar n = 0; n < Nodes; n++) begin : g_node
      logic [Width-1:0] sum;
      if (j == 0) begin : g_input
        assign sum = data_i[n*Width+:Width];
      end else if (2 * n + 1 < carmen_pkg::tree_nodes(NumInputs, j - 1)) begin : g_pair
        always_ff @(posedge clk_i) begin
          if (g_level[j-1].valid) begin
            sum <= g_level[j-1].g_node[2*n].sum + g_level[j-1].g_node[2*n+1].sum;
          end
        end
      end else begin : g_single
        always_ff @(posedge clk_i) begin
          if (g_level[j-1].valid) begin
            sum <= g_level[j-1].g_node[2*n].sum;
          end
        end
      end
    end : g_node
  end : g_level

  assign valid_o = g_level[Levels].valid;
  assign tag_o   = g_level[Levels].tag;
  assign sum_o   = g_level[Levels].g_node[0].sum;

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  initial begin
    if (NumInputs < 1) $fatal(1, "carmen_adder_tree: NumInputs must be >= 1");
    if (carmen_pkg::tree_nodes(NumInputs, Levels) != 1)
      $fatal(1, "carmen_adder_tree: tree does not close");
  end
`endif

endmodule
