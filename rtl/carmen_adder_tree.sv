// carmen_adder_tree: the layer-2 reduction over the lanes, a registered binary tree of
// carmen_pkg::clog2(NumInputs) levels (0 for one input: a wire). Sums are modular in Width
// bits; the accumulator proof bounds every partial sum, so they are exact. A tag (the output
// index) travels with the sum.
module carmen_adder_tree import carmen_pkg::*; #(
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
  input  logic [Width-1:0]    data_i [NumInputs],
  /// clog2(NumInputs) cycles after the inputs
  output logic                valid_o,
  output logic [TagWidth-1:0] tag_o,
  output logic [Width-1:0]    sum_o
);

  localparam int unsigned Levels = clog2(NumInputs);

  for (genvar j = 0; j <= Levels; j++) begin : g_level
    localparam int unsigned Nodes = tree_nodes(NumInputs, j);
    logic [Width-1:0]    node [Nodes];
    logic                valid;
    logic [TagWidth-1:0] tag;
    if (j == 0) begin : g_inputs
      assign node  = data_i;
      assign valid = valid_i;
      assign tag   = tag_i;
    end else begin : g_adders
      localparam int unsigned Below = tree_nodes(NumInputs, j - 1);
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
      for (genvar n = 0; n < Nodes; n++) begin : g_node
        if (2 * n + 1 < Below) begin : g_pair
          always_ff @(posedge clk_i) begin
            if (g_level[j-1].valid) begin
              node[n] <= g_level[j-1].node[2*n] + g_level[j-1].node[2*n+1];
            end
          end
        end else begin : g_single
          always_ff @(posedge clk_i) begin
            if (g_level[j-1].valid) begin
              node[n] <= g_level[j-1].node[2*n];
            end
          end
        end
      end : g_node
    end
  end : g_level

  assign valid_o = g_level[Levels].valid;
  assign tag_o   = g_level[Levels].tag;
  assign sum_o   = g_level[Levels].node[0];

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  initial begin
    if (NumInputs < 1) $fatal(1, "carmen_adder_tree: NumInputs must be >= 1");
    if (tree_nodes(NumInputs, Levels) != 1) $fatal(1, "carmen_adder_tree: tree does not close");
  end
`endif

endmodule
