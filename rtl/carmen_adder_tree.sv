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

  for (genvar j = 0; j <= Levels; j++) begin : g_level
    localparam int unsigned Nodes = carmen_pkg::tree_nodes(NumInputs, j);
    logic [Nodes*Width-1:0] node;  // node n in bits [n Width +: Width]
    logic                valid;
    logic [TagWidth-1:0] tag;
    if (j == 0) begin : g_inputs
      assign node  = data_i;
      assign valid = valid_i;
      assign tag   = tag_i;
    end else begin : g_adders
      localparam int unsigned Below = carmen_pkg::tree_nodes(NumInputs, j - 1);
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
              node[n*Width+:Width] <= g_level[j-1].node[2*n*Width+:Width] +
                                      g_level[j-1].node[(2*n+1)*Width+:Width];
            end
          end
        end else begin : g_single
          always_ff @(posedge clk_i) begin
            if (g_level[j-1].valid) begin
              node[n*Width+:Width] <= g_level[j-1].node[2*n*Width+:Width];
            end
          end
        end
      end : g_node
    end
  end : g_level

  assign valid_o = g_level[Levels].valid;
  assign tag_o   = g_level[Levels].tag;
  assign sum_o   = g_level[Levels].node[Width-1:0];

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
