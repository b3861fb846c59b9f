// carmen_lane: one MAC lane, shared by both layers (docs/datapath.md, "Micro-architecture"):
// one multiplier, the layer-1 accumulator with its activation unit (which writes h_l[k] into
// the core's h memory), and the layer-2 partial sum. The weights come from carmen_weights and
// h_l from the core, both read at issue. The core's sequencer issues one step per cycle to every
// lane; a step issued at cycle c has its product in the accumulator at c + carmen_pkg::MacDepth:
//   c      weight (and h) read requested (carmen_weights, the core's h memory)
//   c + 1  weight, operand registered (the slope broadcast by the core)
//   c + 2  product registered
//   c + 3  accumulated: acc1 = first ? b1 + t : acc1 + t, or p = first ? b + t : p + t (b: b2
//          on lane 0, 0 elsewhere), where
//          t = product >>> drop (AP_TRN of the product to the accumulator's fraction)
module carmen_lane #(
  /// G: this lane's layer-1 neurons and layer-2 inputs
  parameter int unsigned NumGroups      = 27,
  /// slope, weight and accumulator widths; product bits dropped before accumulation
  parameter int unsigned InWidth        = 10,
  parameter int unsigned W1Width        = 12,
  parameter int unsigned W2Width        = 12,
  parameter int unsigned Acc1Width      = 27,
  parameter int          Acc1Frac       = 15,
  parameter int unsigned Acc1Drop       = 0,
  parameter int unsigned Acc2Width      = 22,
  parameter int unsigned Acc2Drop       = 2,
  /// the activation (carmen_act)
  parameter int unsigned ActInWidth     = 11,
  parameter int          ActInFrac      = 7,
  parameter bit          ActInSigned    = 1'b1,
  parameter int unsigned ActInQuant     = 6,
  parameter int unsigned ActInOverflow  = 1,
  parameter int unsigned ActOutWidth    = 7,
  parameter int          ActOutFrac     = 7,
  parameter int unsigned ActOutQuant    = 6,
  parameter int unsigned ActOutOverflow = 1,
  parameter int unsigned SigmoidMethod  = 0,
  parameter int unsigned SigmoidSizeLog2  = 8,
  parameter int          SigmoidRangeLog2 = 3,
  /// the sigmoid table's image
  parameter              SigmoidImage   = "",
  /// the weight-load port's word and address widths (the core's)
  parameter int unsigned LoadWidth      = 28,
  parameter int unsigned LoadAddrWidth  = 13,
  // Derived (not to be overridden)
  localparam int unsigned GroupWidth    = carmen_pkg::index_width(NumGroups)
) (
  input  logic                   clk_i,
  input  logic                   rst_ni,
  // Weight-load port: one word into the sigmoid table
  input  logic                   table_we_i,
  input  logic [LoadAddrWidth-1:0] load_addr_i,
  input  logic [LoadWidth-1:0]   load_data_i,
  // Stage 1, cycle c + 1: operands
  input  logic                   valid_q1_i,
  input  logic                   layer2_q1_i,
  /// the slope x_i, broadcast to every lane
  input  logic [InWidth-1:0]     x_q1_i,
  /// this lane's W1 or W2 word (by the step's layer) and h_l[k] (layer 2)
  input  logic [W1Width-1:0]     w1_q1_i,
  input  logic [W2Width-1:0]     w2_q1_i,
  input  logic [ActOutWidth-1:0] h_q1_i,
  // Stage 2, cycle c + 2: accumulation control
  input  logic                   valid_q2_i,
  input  logic                   layer2_q2_i,
  input  logic                   first_q2_i,
  /// b1[k L + l], the accumulator's start when a layer-1 group begins
  input  logic [Acc1Width-1:0]   bias_i,
  /// the layer-2 partial sum's start: b2[m] on one lane, 0 on the others (the sum over the
  /// lanes is modular, so where b2 goes in changes no bit)
  input  logic [Acc2Width-1:0]   bias2_i,
  // Stage 3, cycle c + 3: acc1 holds group act_grp_i's sum
  input  logic                   act_valid_i,
  input  logic [GroupWidth-1:0]  act_grp_i,
  // Results
  /// h_l[h_addr_o] <= h_data_o (the activation, ActDepth cycles after act_valid_i)
  output logic                   h_we_o,
  output logic [GroupWidth-1:0]  h_addr_o,
  output logic [ActOutWidth-1:0] h_data_o,
  /// layer-2 partial sum p_l (valid the cycle after its last step accumulated)
  output logic [Acc2Width-1:0]   acc2_o,
  /// act_in saturated (pulse)
  output logic                   act_sat_o
);

  localparam int unsigned MulAWidth = carmen_pkg::max2(W1Width, W2Width);
  localparam int unsigned MulBWidth = carmen_pkg::max2(InWidth, ActOutWidth + 1);
  localparam int unsigned ProdWidth = MulAWidth + MulBWidth;
  localparam int unsigned TableAddrWidth =
      carmen_pkg::index_width(carmen_pkg::sigmoid_entries(SigmoidMethod, SigmoidSizeLog2));

  // ---------------------------------------------------------------------------------------------
  // Stage 2: the multiplier (signed weight x signed slope, or x unsigned h)
  // ---------------------------------------------------------------------------------------------
  logic signed [MulAWidth-1:0] mul_a;
  logic signed [MulBWidth-1:0] mul_b;
  logic signed [ProdWidth-1:0] prod_q2;

  always_comb begin
    if (layer2_q1_i) begin
      mul_a = MulAWidth'(signed'(w2_q1_i));
      mul_b = MulBWidth'(signed'({1'b0, h_q1_i}));
    end else begin
      mul_a = MulAWidth'(signed'(w1_q1_i));
      mul_b = MulBWidth'(signed'(x_q1_i));
    end
  end

  always_ff @(posedge clk_i) begin
    if (valid_q1_i) begin
      prod_q2 <= ProdWidth'(mul_a) * ProdWidth'(mul_b);
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Stage 3: accumulators (modular in their widths: the accumulator proof bounds every partial
  // sum, so the final value is exact)
  // ---------------------------------------------------------------------------------------------
  logic signed [ProdWidth-1:0] prod1_trn, prod2_trn;
  logic [Acc1Width-1:0]        term1, acc1_q;
  logic [Acc2Width-1:0]        term2, acc2_q;

  always_comb begin
    prod1_trn = prod_q2 >>> Acc1Drop;
    prod2_trn = prod_q2 >>> Acc2Drop;
    term1     = Acc1Width'(prod1_trn);
    term2     = Acc2Width'(prod2_trn);
  end

  always_ff @(posedge clk_i) begin
    if (valid_q2_i && !layer2_q2_i) begin
      acc1_q <= (first_q2_i ? bias_i : acc1_q) + term1;
    end
    if (valid_q2_i && layer2_q2_i) begin
      acc2_q <= (first_q2_i ? bias2_i : acc2_q) + term2;
    end
  end

  assign acc2_o = acc2_q;

  // Unused by design: a truncated product's bits above its accumulator (the accumulator proof
  // makes them redundant) and the load word's bits above the table's width; which ones depends
  // on the formats.
  logic unused_bits;
  assign unused_bits = ^{prod1_trn, prod2_trn, load_data_i, load_addr_i};

  // ---------------------------------------------------------------------------------------------
  // Activation: acc1 -> h_l[k]
  // ---------------------------------------------------------------------------------------------
  carmen_act #(
    .Acc1Width       (Acc1Width),
    .Acc1Frac        (Acc1Frac),
    .ActInWidth      (ActInWidth),
    .ActInFrac       (ActInFrac),
    .ActInSigned     (ActInSigned),
    .ActInQuant      (ActInQuant),
    .ActInOverflow   (ActInOverflow),
    .ActOutWidth     (ActOutWidth),
    .ActOutFrac      (ActOutFrac),
    .ActOutQuant     (ActOutQuant),
    .ActOutOverflow  (ActOutOverflow),
    .SigmoidMethod   (SigmoidMethod),
    .SigmoidSizeLog2 (SigmoidSizeLog2),
    .SigmoidRangeLog2(SigmoidRangeLog2),
    .SigmoidImage    (SigmoidImage),
    .NumGroups       (NumGroups)
  ) u_act (
    .clk_i,
    .rst_ni,
    .table_we_i   (table_we_i),
    .table_waddr_i(TableAddrWidth'(load_addr_i)),
    .table_wdata_i(load_data_i[ActOutWidth-1:0]),
    .valid_i (act_valid_i),
    .acc_i   (acc1_q),
    .grp_i   (act_grp_i),
    .h_we_o,
    .h_addr_o,
    .h_data_o,
    .sat_o   (act_sat_o)
  );

endmodule
