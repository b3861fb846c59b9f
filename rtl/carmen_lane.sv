// carmen_lane: one MAC lane, shared by both layers (docs/datapath.md, "Micro-architecture").
// Its weight banks (layer 1 by output neuron, layer 2 by input; two block RAMs initialised from
// their images, or both in one iCE40 SPRAM filled by the load port), one multiplier, the layer-1
// accumulator with its activation unit writing h_l, and the layer-2 partial sum. The core's
// sequencer issues one step per cycle to every lane; a step issued at cycle c has its product
// in the accumulator at c + carmen_pkg::MacDepth:
//   c      weight (and h) read requested
//   c + 1  weight, operand registered (the slope broadcast by the core)
//   c + 2  product registered
//   c + 3  accumulated: acc1 = first ? b1 + t : acc1 + t, or p = first ? b + t : p + t (b: b2
//          on lane 0, 0 elsewhere), where
//          t = product >>> drop (AP_TRN of the product to the accumulator's fraction)
module carmen_lane #(
  parameter int unsigned NumInputs      = 216,
  parameter int unsigned NumOutputs     = 27,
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
  /// images: this lane's banks and the sigmoid table
  parameter              W1Image        = "",
  parameter              W2Image        = "",
  parameter              SigmoidImage   = "",
  /// a carmen_pkg::WeightRam* code: two image-initialised banks, or one iCE40 SPRAM
  parameter int unsigned WeightRam      = 0,
  /// the weight-load port's word and address widths (the core's)
  parameter int unsigned LoadWidth      = 28,
  parameter int unsigned LoadAddrWidth  = 13,
  // Derived (not to be overridden)
  localparam int unsigned GroupWidth    = carmen_pkg::index_width(NumGroups),
  localparam int unsigned W1AddrWidth   = carmen_pkg::index_width(NumGroups * NumInputs),
  localparam int unsigned W2AddrWidth   = carmen_pkg::index_width(NumGroups * NumOutputs)
) (
  input  logic                   clk_i,
  input  logic                   rst_ni,
  // Weight-load port: one word into this lane's W1 bank, W2 bank or sigmoid table
  input  logic                   w1_we_i,
  input  logic                   w2_we_i,
  input  logic                   table_we_i,
  input  logic [LoadAddrWidth-1:0] load_addr_i,
  input  logic [LoadWidth-1:0]   load_data_i,
  // Issue, cycle c: reads
  /// layer-1 step: read W1 bank word w1_addr_i = k n_in + i
  input  logic                   rd1_i,
  input  logic [W1AddrWidth-1:0] w1_addr_i,
  /// layer-2 step: read W2 bank word w2_addr_i = m G + k and h_l[h_addr_i = k]
  input  logic                   rd2_i,
  input  logic [W2AddrWidth-1:0] w2_addr_i,
  input  logic [GroupWidth-1:0]  h_addr_i,
  /// this read of h_l[k] is the frame's last (m = n_out - 1): for the hazard assertions
  input  logic                   h_last_read_i,
  // Stage 1, cycle c + 1: operands
  input  logic                   valid_q1_i,
  input  logic                   layer2_q1_i,
  /// the slope x_i, broadcast to every lane
  input  logic [InWidth-1:0]     x_q1_i,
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
  // Stage 1: weight banks, h_l
  // ---------------------------------------------------------------------------------------------
  logic [W1Width-1:0]     w1_q1;
  logic [W2Width-1:0]     w2_q1;
  logic [ActOutWidth-1:0] h_q1;
  (* no_rw_check *) logic [ActOutWidth-1:0] h_mem [NumGroups];
  logic                   h_we;
  logic [GroupWidth-1:0]  h_waddr;
  logic [ActOutWidth-1:0] h_wdata;

  if (WeightRam == carmen_pkg::WeightRamIce40Spram) begin : g_spram
    // W1 bank word a at a, W2 bank word a at G n_in + a; both read into one word, which the
    // multiplier takes as W1 or W2 by the step's layer. The load port writes only while no step
    // reads.
    localparam int unsigned W1Words   = NumGroups * NumInputs;
    localparam int unsigned Words     = NumGroups * (NumInputs + NumOutputs);
    localparam int unsigned RamWidth  = carmen_pkg::max2(W1Width, W2Width);
    localparam int unsigned AddrWidth = carmen_pkg::index_width(Words);
    logic [AddrWidth-1:0] addr;
    logic [RamWidth-1:0]  wdata, rdata;
    always_comb begin
      if (w1_we_i || w2_we_i) begin
        addr = w2_we_i ? AddrWidth'(W1Words) + AddrWidth'(load_addr_i) : AddrWidth'(load_addr_i);
      end else begin
        addr = rd2_i ? AddrWidth'(W1Words) + AddrWidth'(w2_addr_i) : AddrWidth'(w1_addr_i);
      end
      wdata = w2_we_i ? RamWidth'(load_data_i[W2Width-1:0]) : RamWidth'(load_data_i[W1Width-1:0]);
    end
    carmen_spram #(
      .Width(RamWidth),
      .Depth(Words)
    ) u_weights (
      .clk_i,
      .req_i  (rd1_i || rd2_i),
      .we_i   (w1_we_i || w2_we_i),
      .addr_i (addr),
      .wdata_i(wdata),
      .data_o (rdata)
    );
    assign w1_q1 = rdata[W1Width-1:0];
    assign w2_q1 = rdata[W2Width-1:0];
    // The image names are the block-RAM banks' (SPRAM has none); the word's high bits are the
    // other layer's when the widths differ.
    logic unused_spram;
    assign unused_spram = ^{W1Image, W2Image, rdata};
  end else begin : g_banks
    carmen_bank #(
      .Width    (W1Width),
      .Depth    (NumGroups * NumInputs),
      .ImageFile(W1Image)
    ) u_w1_bank (
      .clk_i,
      .req_i  (rd1_i),
      .addr_i (w1_addr_i),
      .data_o (w1_q1),
      .we_i   (w1_we_i),
      .waddr_i(W1AddrWidth'(load_addr_i)),
      .wdata_i(load_data_i[W1Width-1:0])
    );

    carmen_bank #(
      .Width    (W2Width),
      .Depth    (NumGroups * NumOutputs),
      .ImageFile(W2Image)
    ) u_w2_bank (
      .clk_i,
      .req_i  (rd2_i),
      .addr_i (w2_addr_i),
      .data_o (w2_q1),
      .we_i   (w2_we_i),
      .waddr_i(W2AddrWidth'(load_addr_i)),
      .wdata_i(load_data_i[W2Width-1:0])
    );
  end

  // h_l: written by the activation unit, read by layer-2 steps (no reset: every word is written
  // by a frame's layer 1 before its layer 2 reads it, which the assertions below check).
  always_ff @(posedge clk_i) begin
    if (h_we) begin
      h_mem[h_waddr] <= h_wdata;
    end
    if (rd2_i) begin
      h_q1 <= h_mem[h_addr_i];
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Stage 2: the multiplier (signed weight x signed slope, or x unsigned h)
  // ---------------------------------------------------------------------------------------------
  logic signed [MulAWidth-1:0] mul_a;
  logic signed [MulBWidth-1:0] mul_b;
  logic signed [ProdWidth-1:0] prod_q2;

  always_comb begin
    if (layer2_q1_i) begin
      mul_a = MulAWidth'(signed'(w2_q1));
      mul_b = MulBWidth'(signed'({1'b0, h_q1}));
    end else begin
      mul_a = MulAWidth'(signed'(w1_q1));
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
  // makes them redundant) and the load word's bits above a bank's width; which ones depends on
  // the formats.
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
    .h_we_o  (h_we),
    .h_addr_o(h_waddr),
    .h_data_o(h_wdata),
    .sat_o   (act_sat_o)
  );

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  // h_l[k] is fresh from its write by this frame's layer 1 until this frame's last layer-2 read
  // of it: layer 2 never reads a stale word (the bubble B is long enough) and layer 1 of the next
  // frame never overwrites one still to be read (h is single-buffered).
  logic [NumGroups-1:0] h_fresh_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      h_fresh_q <= '0;
    end else begin
      if (rd2_i && h_last_read_i) h_fresh_q[h_addr_i] <= 1'b0;
      if (h_we) h_fresh_q[h_waddr] <= 1'b1;
    end
  end
  HReadAfterWrite: assert property (@(posedge clk_i) disable iff (!rst_ni)
      rd2_i |-> h_fresh_q[h_addr_i])
    else $error("carmen_lane: layer 2 reads h_l[%0d] before layer 1 wrote it", h_addr_i);
  HNotOverwrittenUnread: assert property (@(posedge clk_i) disable iff (!rst_ni)
      h_we |-> !h_fresh_q[h_waddr])
    else $error("carmen_lane: h_l[%0d] overwritten before layer 2 read it", h_waddr);
  OneLayerPerStep: assert property (@(posedge clk_i) disable iff (!rst_ni) !(rd1_i && rd2_i))
    else $error("carmen_lane: a step of both layers at once");
`endif

endmodule
