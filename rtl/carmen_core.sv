// carmen_core: the quantised CARMEN network as a streaming core (docs/datapath.md): 216 slopes
// in, 27 Zernike coefficients out, AXI4-Stream-style valid/ready with a last flag on both sides.
//
// NumLanes MAC lanes (carmen_lane) serve both layers in turn, one multiply-accumulate step per
// lane per cycle. Layer 1 runs output-stationary over G = ceil(NumHidden / NumLanes) groups of
// NumInputs steps (group 0 consumes the slopes as they arrive, groups 1..G-1 read the slope
// buffer), each lane's activation unit writes h_l[k]; after a bubble of
// B = max(0, MacDepth + ActDepth - G) cycles layer 2 runs input-split, NumOutputs outputs of G
// steps (lane 0's partial sum starting from b2[m]), and an adder tree over the lanes gives
// z_m = sum_l p_l, narrowed into a NumOutputs-deep output FIFO (rescaled and rounded in one
// stage, the overflow mode in the next). Cycle behaviour (hls/include/carmen_hls/latency.h):
//   with a slope accepted every cycle from cycle 0 and the output never stalled, layer-1 steps
//   issue from cycle 1, frames start every II = G (NumInputs + NumOutputs) + B cycles, and the
//   last Zernike is valid at cycle II + MacDepth + clog2(NumLanes) + OutDepth (carmen_pkg).
//
// Formats are ap_fixed raw words (value = raw * 2^-Frac); every *Frac may be negative. The
// weight banks follow `carmen quantize --lanes NumLanes` (quant::weight_banks, input_banks).
// Nothing numeric is built in: the testbench passes every format from the quantiser's manifest.
module carmen_core #(
  /// MAC lanes, shared by both layers
  parameter int unsigned NumLanes         = 8,
  /// network shape
  parameter int unsigned NumInputs        = 216,
  parameter int unsigned NumHidden        = 216,
  parameter int unsigned NumOutputs       = 27,
  /// slopes (signed)
  parameter int unsigned InWidth          = 10,
  parameter int          InFrac           = 7,
  /// layer-1 weights (signed)
  parameter int unsigned W1Width          = 12,
  parameter int          W1Frac           = 8,
  /// layer-1 biases (signed, at the accumulator's fraction)
  parameter int unsigned B1Width          = 27,
  parameter int          B1Frac           = 15,
  /// layer-1 accumulator; product bits truncated (AP_TRN) before accumulation
  parameter int unsigned Acc1Width        = 27,
  parameter int          Acc1Frac         = 15,
  parameter int unsigned Acc1Drop         = 0,
  /// act_in, the sigmoid's input; Quant / Overflow: carmen_pkg::Quant* / Ovf* codes
  parameter int unsigned ActInWidth       = 11,
  parameter int          ActInFrac        = 7,
  parameter bit          ActInSigned      = 1'b1,
  parameter int unsigned ActInQuant       = 6,
  parameter int unsigned ActInOverflow    = 1,
  /// act_out, the sigmoid's output (unsigned, at most 1 integer bit)
  parameter int unsigned ActOutWidth      = 7,
  parameter int          ActOutFrac       = 7,
  parameter int unsigned ActOutQuant      = 6,
  parameter int unsigned ActOutOverflow   = 1,
  /// layer-2 weights (signed)
  parameter int unsigned W2Width          = 12,
  parameter int          W2Frac           = 2,
  /// layer-2 biases (signed, at the accumulator's fraction)
  parameter int unsigned B2Width          = 22,
  parameter int          B2Frac           = 7,
  /// layer-2 accumulator and dropped product bits
  parameter int unsigned Acc2Width        = 22,
  parameter int          Acc2Frac         = 7,
  parameter int unsigned Acc2Drop         = 2,
  /// the Zernikes
  parameter int unsigned OutWidth         = 12,
  parameter int          OutFrac          = -2,
  parameter bit          OutSigned        = 1'b1,
  parameter int unsigned OutQuant         = 6,
  parameter int unsigned OutOverflow      = 1,
  /// a carmen_pkg::Sigmoid* code; table of 2^SigmoidSizeLog2 bins over [0, 2^SigmoidRangeLog2)
  parameter int unsigned SigmoidMethod    = 0,
  parameter int unsigned SigmoidSizeLog2  = 8,
  parameter int          SigmoidRangeLog2 = 3,
  /// $readmemh images of `carmen quantize`: lane l's banks are <prefix><l>.mem
  /// a carmen_pkg::WeightRam* code: where the lanes keep their weights (carmen_weights).
  /// WeightRamBanks: two block RAMs per lane, initialised from the images below (and rewritable
  /// by the load port); WeightRamIce40Spram: one SB_SPRAM256KA per lane, which only the load
  /// port fills; WeightRamIce40SpramPairs: one SPRAM per lane pair (8-bit W1).
  parameter int unsigned WeightRam        = 0,
  /// (strings of at most carmen_pkg::NameChars characters)
  parameter              W1ImagePrefix    = "w1_lane",
  parameter              W2ImagePrefix    = "w2_lane",
  parameter              B1Image          = "b1.mem",
  parameter              B2Image          = "b2.mem",
  parameter              SigmoidImage     = "sigmoid.mem",
  // Derived (not to be overridden)
  /// the weight-load port's word: the widest image word
  localparam int unsigned LoadWidth       =
      carmen_pkg::load_width(W1Width, W2Width, B1Width, B2Width, ActOutWidth)
) (
  input  logic                clk_i,
  /// asynchronous, active low
  // The assertions' `disable iff (!rst_ni)` reads the reset as a level beside the flops' async
  // use of it; that is what a reset-aware assertion is, not a second reset.
  /* verilator lint_off SYNCASYNCNET */
  input  logic                rst_ni,
  /* verilator lint_on SYNCASYNCNET */
  // Slopes in (AXI4-Stream slave): one raw word per transfer in carmen order, last on the
  // NumInputs-th
  input  logic                s_valid_i,
  output logic                s_ready_o,
  input  logic [InWidth-1:0]  s_data_i,
  input  logic                s_last_i,
  // Zernikes out (AXI4-Stream master): one raw word per transfer, last on the NumOutputs-th
  output logic                m_valid_o,
  input  logic                m_ready_i,
  output logic [OutWidth-1:0] m_data_o,
  output logic                m_last_o,
  // Weight-load port (AXI4-Stream slave): the words of every image in the manifest's order
  // (each lane's W1 bank, b1, the sigmoid table unless PLAN, each lane's W2 bank, b2), each in
  // the low bits; w_last_i on the last. From the cycle after w_valid_i rises no new frame
  // starts; the words go in once the core is idle (no slope buffered, nothing in flight), one a
  // cycle, and slopes wait until the load and the bias chain reload (NumLanes + 2) are done.
  input  logic                w_valid_i,
  output logic                w_ready_o,
  input  logic [LoadWidth-1:0] w_data_i,
  input  logic                w_last_i,
  // Status, sticky until reset
  /// a layer-1 sum saturated (overflowed) act_in
  output logic                act_sat_o,
  /// a Zernike saturated (overflowed) the output format
  output logic                out_sat_o,
  /// s_last_i disagreed with the slope count (the core frames by count)
  output logic                frame_err_o,
  /// w_last_i disagreed with the load word count
  output logic                load_err_o
);

  // ---------------------------------------------------------------------------------------------
  // Derived sizes
  // ---------------------------------------------------------------------------------------------
  localparam int unsigned NumGroups    = carmen_pkg::ceil_div(NumHidden, NumLanes);
  localparam int unsigned BubbleCycles =
      carmen_pkg::MacDepth + carmen_pkg::ActDepth > NumGroups ?
      carmen_pkg::MacDepth + carmen_pkg::ActDepth - NumGroups : 0;
  localparam int unsigned GroupWidth   = carmen_pkg::index_width(NumGroups);
  localparam int unsigned InIdxWidth   = carmen_pkg::index_width(NumInputs);
  localparam int unsigned OutIdxWidth  = carmen_pkg::index_width(NumOutputs);
  localparam int unsigned LaneIdxWidth = carmen_pkg::index_width(NumLanes);
  localparam int unsigned W1AddrWidth  = carmen_pkg::index_width(NumGroups * NumInputs);
  localparam int unsigned W2AddrWidth  = carmen_pkg::index_width(NumGroups * NumOutputs);
  localparam int unsigned SlopeAddrWidth = carmen_pkg::index_width(2 * NumInputs);
  localparam int unsigned FillWidth    = carmen_pkg::clog2(NumInputs + 1);
  localparam int unsigned BubbleWidth  = carmen_pkg::index_width(BubbleCycles + 1);
  localparam int unsigned CreditWidth  = carmen_pkg::clog2(NumOutputs + 1);
  localparam int unsigned B1AddrWidth  = carmen_pkg::index_width(NumHidden);
  localparam int unsigned ChainAddrWidth = carmen_pkg::index_width(NumGroups * NumLanes);
  localparam int unsigned Entries      =
      carmen_pkg::sigmoid_entries(SigmoidMethod, SigmoidSizeLog2);
  localparam bit          HasTable     = SigmoidMethod != carmen_pkg::SigmoidPlan;
  localparam int unsigned LoadAddrWidth = carmen_pkg::index_width(carmen_pkg::max2(
      carmen_pkg::max2(NumGroups * NumInputs, NumGroups * NumOutputs),
      carmen_pkg::max2(NumHidden, Entries)));
  /// cycles without a step after which nothing is in flight
  localparam int unsigned DrainCycles  = carmen_pkg::MacDepth + carmen_pkg::ActDepth +
                                         carmen_pkg::clog2(NumLanes) + carmen_pkg::OutDepth;
  localparam int unsigned QuietWidth   = carmen_pkg::index_width(DrainCycles + 1);
  /// The output narrowing's width (carmen_narrow.svh), with its two guard bits
  localparam int          NarrowWidth  = 2 + carmen_pkg::max_int(
      carmen_pkg::max_int(Acc2Width, OutWidth), Acc2Frac - OutFrac);

`include "carmen_narrow.svh"

  typedef enum logic {
    PhaseLayer1 = 1'b0,
    PhaseLayer2 = 1'b1
  } phase_e;

  /// One step travelling down the MAC pipeline beside the lanes' data.
  typedef struct packed {
    logic                   valid;
    logic                   layer2;  // 0: layer 1 (acc1), 1: layer 2 (p)
    logic                   first;   // first step of a sum (layer 1: i = 0; layer 2: k = 0)
    logic                   last;    // last step of a sum (layer 1: i = n_in - 1; 2: k = G - 1)
    logic [GroupWidth-1:0]  grp;     // k
    logic [OutIdxWidth-1:0] out;     // m (layer 2)
  } step_t;

  // ---------------------------------------------------------------------------------------------
  // Slope buffer: two frames; the one being written and the one layer 1 reads may coincide
  // (group 0 follows the input), and a buffer is free again after layer 1's last read of it.
  // ---------------------------------------------------------------------------------------------
  (* no_rw_check *) logic [InWidth-1:0] slope_mem [2 * NumInputs];
  logic [FillWidth-1:0] fill_q [2];
  logic [FillWidth-1:0] fill_kept [2];  // fill_q once layer 1 has released its buffer
  logic                 wr_buf_q;
  logic                 wr_last;  // the slope offered is its frame's last
  logic                 accept;
  logic                 init_done_q;
  logic                 release_buf;
  logic                 rd_buf_q, rd_buf_d;

  logic loading_q, load_pending_q, core_idle;

  // A pending weight load goes first: no new frame starts once w_valid_i has been seen high (a
  // frame already started completes), so the core drains and the load goes in between frames.
  // Registered, so that s_ready_o depends on no input.
  assign s_ready_o = init_done_q && !loading_q && !(load_pending_q && fill_q[wr_buf_q] == '0) &&
                     32'(fill_q[wr_buf_q]) != NumInputs;
  assign accept    = s_valid_i && s_ready_o;
  assign wr_last   = 32'(fill_q[wr_buf_q]) == NumInputs - 1;

  // The combinational logic here and below reads no input port: a transfer (accept, pop,
  // load_accept) takes effect in the flops. A simulator evaluates logic that an input drives at
  // every input change, logic that only state drives once a cycle (the speed of the benches).
  always_comb begin
    // Each buffer by a constant index (Yosys 0.23 writes no array element by a variable one).
    for (int b = 0; b < 2; b++) begin
      fill_kept[b] = release_buf && rd_buf_q == 1'(b) ? '0 : fill_q[b];
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      fill_q[0] <= '0;
      fill_q[1] <= '0;
      wr_buf_q  <= 1'b0;
    end else begin
      fill_q[0] <= accept && !wr_buf_q ? fill_q[0] + 1'b1 : fill_kept[0];
      fill_q[1] <= accept && wr_buf_q ? fill_q[1] + 1'b1 : fill_kept[1];
      wr_buf_q  <= accept && wr_last ? ~wr_buf_q : wr_buf_q;
    end
  end

  function automatic logic [SlopeAddrWidth-1:0] slope_addr(logic buffer,
                                                           logic [FillWidth-1:0] index);
    slope_addr = buffer ? SlopeAddrWidth'(NumInputs) + SlopeAddrWidth'(index)
                        : SlopeAddrWidth'(index);
  endfunction

  always_ff @(posedge clk_i) begin
    if (accept) begin
      slope_mem[slope_addr(wr_buf_q, fill_q[wr_buf_q])] <= s_data_i;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Sequencer: one step per cycle for every lane
  // ---------------------------------------------------------------------------------------------
  phase_e                 phase_q, phase_d;
  logic [GroupWidth-1:0]  grp_q, grp_d;
  logic [InIdxWidth-1:0]  in_q, in_d;
  logic [OutIdxWidth-1:0] out_q, out_d;
  logic [W1AddrWidth-1:0] w1_addr_q, w1_addr_d;
  logic [W2AddrWidth-1:0] w2_addr_q, w2_addr_d;
  logic [BubbleWidth-1:0] bubble_q, bubble_d;
  logic [CreditWidth-1:0] credit_q, credit_left;  // credit_left: less this cycle's output
  logic                   grp_last, in_last, out_last, slope_ready, issue1, issue2, pop;
  logic [FillWidth-1:0]   fill_rd;  // slopes of the frame layer 1 reads
  step_t                  step_d, step_q1, step_q2, step_q3;

  always_comb begin
    grp_last    = 32'(grp_q) == NumGroups - 1;
    in_last     = 32'(in_q) == NumInputs - 1;
    out_last    = 32'(out_q) == NumOutputs - 1;
    // Group 0 waits for its slope (accepted at cycle i, used at i + 1); later groups find the
    // whole frame in the buffer.
    fill_rd     = fill_q[rd_buf_q];
    slope_ready = grp_q != '0 || 32'(fill_rd) > 32'(in_q);
    issue1      = phase_q == PhaseLayer1 && init_done_q && slope_ready;
    // Layer 2 starts after the bubble; an output starts only with a FIFO entry reserved for it.
    issue2      = phase_q == PhaseLayer2 && bubble_q == '0 && (grp_q != '0 || credit_q != '0);

    phase_d     = phase_q;
    grp_d       = grp_q;
    in_d        = in_q;
    out_d       = out_q;
    w1_addr_d   = w1_addr_q;
    w2_addr_d   = w2_addr_q;
    bubble_d    = bubble_q;
    rd_buf_d    = rd_buf_q;
    release_buf = 1'b0;

    if (issue1) begin
      w1_addr_d = w1_addr_q + 1'b1;
      if (in_last) begin
        in_d = '0;
        if (grp_last) begin
          grp_d       = '0;
          w1_addr_d   = '0;
          phase_d     = PhaseLayer2;
          bubble_d    = BubbleWidth'(BubbleCycles);
          release_buf = 1'b1;  // layer 1 is done with this frame's slopes
          rd_buf_d    = ~rd_buf_q;
        end else begin
          grp_d = grp_q + 1'b1;
        end
      end else begin
        in_d = in_q + 1'b1;
      end
    end

    if (phase_q == PhaseLayer2 && bubble_q != '0) begin
      bubble_d = bubble_q - 1'b1;
    end

    if (issue2) begin
      w2_addr_d = w2_addr_q + 1'b1;
      if (grp_last) begin
        grp_d = '0;
        if (out_last) begin
          out_d     = '0;
          w2_addr_d = '0;
          phase_d   = PhaseLayer1;
        end else begin
          out_d = out_q + 1'b1;
        end
      end else begin
        grp_d = grp_q + 1'b1;
      end
    end

    credit_left = credit_q - CreditWidth'(issue2 && grp_q == '0);

    step_d.valid  = issue1 || issue2;
    step_d.layer2 = issue2;
    step_d.first  = issue2 ? grp_q == '0 : in_q == '0;
    step_d.last   = issue2 ? grp_last : in_last;
    step_d.grp    = grp_q;
    step_d.out    = out_q;
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      phase_q   <= PhaseLayer1;
      grp_q     <= '0;
      in_q      <= '0;
      out_q     <= '0;
      w1_addr_q <= '0;
      w2_addr_q <= '0;
      bubble_q  <= '0;
      rd_buf_q  <= 1'b0;
      credit_q  <= CreditWidth'(NumOutputs);
      step_q1   <= '0;
      step_q2   <= '0;
      step_q3   <= '0;
    end else begin
      phase_q   <= phase_d;
      grp_q     <= grp_d;
      in_q      <= in_d;
      out_q     <= out_d;
      w1_addr_q <= w1_addr_d;
      w2_addr_q <= w2_addr_d;
      bubble_q  <= bubble_d;
      rd_buf_q  <= rd_buf_d;
      credit_q  <= credit_left + CreditWidth'(pop);
      step_q1   <= step_d;
      step_q2   <= step_q1;
      step_q3   <= step_q2;
    end
  end

  // The slope for a layer-1 step, read at issue: registered beside the weights (stage 1).
  logic [InWidth-1:0] x_q1;
  always_ff @(posedge clk_i) begin
    if (issue1) begin
      x_q1 <= slope_mem[slope_addr(rd_buf_q, FillWidth'(in_q))];
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Layer-1 biases: one b1 bank read word by word into a chain of NumLanes registers; the chain
  // holds the next group's b1[k L + l] when that group's first product accumulates, and the
  // following group's load starts right after (NumLanes + 2 cycles, well within a group's
  // NumInputs). After reset the first load runs before s_ready_o rises.
  // ---------------------------------------------------------------------------------------------
  logic [ChainAddrWidth-1:0] ld_addr_q, ld_addr_d;
  logic [LaneIdxWidth:0]    ld_left_q, ld_left_d;   // reads still to request in this load
  logic                     ld_req, ld_pad, ld_shift_q, ld_pad_q, ld_last_q;
  logic                     chain_full_q, chain_full_d, init_done_d, consume, load_done;
  logic [B1Width-1:0]       b1_word;
  logic [Acc1Width-1:0]     chain_q [NumLanes];

  assign ld_req  = ld_left_q != '0;
  assign ld_pad  = 32'(ld_addr_q) >= NumHidden;  // padding neurons: bias 0
  // The first product of a layer-1 group takes the chain's biases.
  assign consume = step_q2.valid && !step_q2.layer2 && step_q2.first;

  always_comb begin
    ld_addr_d    = ld_addr_q;
    ld_left_d    = ld_left_q;
    if (ld_req) begin
      ld_addr_d = 32'(ld_addr_q) == NumGroups * NumLanes - 1 ? '0 : ld_addr_q + 1'b1;
      ld_left_d = ld_left_q - 1'b1;
    end
    if (consume) begin
      ld_left_d = (LaneIdxWidth + 1)'(NumLanes);
    end
    chain_full_d = consume ? 1'b0 : (chain_full_q || (ld_shift_q && ld_last_q));
    init_done_d  = init_done_q || (ld_shift_q && ld_last_q);
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      ld_addr_q    <= '0;
      ld_left_q    <= (LaneIdxWidth + 1)'(NumLanes);  // group 0's biases first
      ld_shift_q   <= 1'b0;
      ld_pad_q     <= 1'b0;
      ld_last_q    <= 1'b0;
      chain_full_q <= 1'b0;
      init_done_q  <= 1'b0;
    end else begin
      // New weights (load_done): group 0's biases again, before any slope.
      ld_addr_q    <= load_done ? '0 : ld_addr_d;
      ld_left_q    <= load_done ? (LaneIdxWidth + 1)'(NumLanes) : ld_left_d;
      ld_shift_q   <= ld_req;
      ld_pad_q     <= ld_pad;
      ld_last_q    <= ld_req && ld_left_q == (LaneIdxWidth + 1)'(1);
      chain_full_q <= chain_full_d && !load_done;
      init_done_q  <= init_done_d && !load_done;
    end
  end

  logic b1_we, b2_we, table_we, load_accept;
  logic [LoadAddrWidth-1:0] load_addr;

  carmen_bank #(
    .Width    (B1Width),
    .Depth    (NumHidden),
    .ImageFile(B1Image)
  ) u_b1_bank (
    .clk_i,
    .req_i  (ld_req && !ld_pad),
    .addr_i (B1AddrWidth'(ld_addr_q)),
    .data_o (b1_word),
    .we_i   (b1_we),
    .waddr_i(B1AddrWidth'(load_addr)),
    .wdata_i(w_data_i[B1Width-1:0])
  );

  for (genvar l = 0; l < NumLanes; l++) begin : g_chain
    if (l + 1 < NumLanes) begin : g_shift
      always_ff @(posedge clk_i) begin
        if (ld_shift_q) chain_q[l] <= chain_q[l+1];
      end
    end else begin : g_tail
      always_ff @(posedge clk_i) begin
        if (ld_shift_q) chain_q[l] <= ld_pad_q ? '0 : Acc1Width'(signed'(b1_word));
      end
    end
  end : g_chain

  // ---------------------------------------------------------------------------------------------
  // Lanes
  // ---------------------------------------------------------------------------------------------
  logic [NumLanes*Acc2Width-1:0] partial;  // lane l's in bits [l Acc2Width +: Acc2Width]
  logic [NumLanes-1:0]  lane_sat;
  logic [NumLanes-1:0]  w1_sel, w2_sel;  // the lane whose W1 / W2 word the load port offers
  logic [Acc2Width-1:0] b2_start;  // b2[m] for the layer-2 step in stage 2 (below)

  logic [NumLanes*W1Width-1:0]     w1_q1;  // lane l's in bits [l W1Width +: W1Width]
  logic [NumLanes*W2Width-1:0]     w2_q1;
  logic [NumLanes*ActOutWidth-1:0] h_q1, h_wdata;
  logic [NumLanes*GroupWidth-1:0]  h_waddr;
  logic [NumLanes-1:0]             h_we;

  carmen_weights #(
    .NumLanes     (NumLanes),
    .NumInputs    (NumInputs),
    .NumOutputs   (NumOutputs),
    .NumGroups    (NumGroups),
    .W1Width      (W1Width),
    .W2Width      (W2Width),
    .WeightRam    (WeightRam),
    .W1ImagePrefix(W1ImagePrefix),
    .W2ImagePrefix(W2ImagePrefix),
    .LoadWidth    (LoadWidth),
    .LoadAddrWidth(LoadAddrWidth)
  ) u_weights (
    .clk_i,
    .load_we_i  (load_accept),
    .w1_sel_i   (w1_sel),
    .w2_sel_i   (w2_sel),
    .load_addr_i(load_addr),
    .load_data_i(w_data_i),
    .rd1_i      (issue1),
    .w1_addr_i  (w1_addr_q),
    .rd2_i      (issue2),
    .w2_addr_i  (w2_addr_q),
    .w1_o       (w1_q1),
    .w2_o       (w2_q1)
  );

  // h: every lane's h_l[k] side by side in word k of one memory. The lanes' activations write
  // in lockstep (one group's sums at once) and layer 2 reads h_l[k] of every lane at once, so
  // one memory NumLanes x ActOutWidth bits wide serves them all (asserted below).
  // Read, then a blocking write, as carmen_bank does (the same memory; no delayed-write shadow).
  (* no_rw_check *) logic [NumLanes*ActOutWidth-1:0] h_mem [NumGroups];
  always_ff @(posedge clk_i) begin
    if (issue2) begin
      h_q1 <= h_mem[grp_q];
    end
    if (h_we[0]) begin
      /* verilator lint_off BLKSEQ */
      h_mem[h_waddr[GroupWidth-1:0]] = h_wdata;
      /* verilator lint_on BLKSEQ */
    end
  end

  for (genvar l = 0; l < NumLanes; l++) begin : g_lane
    carmen_lane #(
      .NumGroups       (NumGroups),
      .InWidth         (InWidth),
      .W1Width         (W1Width),
      .W2Width         (W2Width),
      .Acc1Width       (Acc1Width),
      .Acc1Frac        (Acc1Frac),
      .Acc1Drop        (Acc1Drop),
      .Acc2Width       (Acc2Width),
      .Acc2Drop        (Acc2Drop),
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
      .LoadWidth       (LoadWidth),
      .LoadAddrWidth   (LoadAddrWidth)
    ) u_lane (
      .clk_i,
      .rst_ni,
      .table_we_i (table_we),
      .load_addr_i(load_addr),
      .load_data_i(w_data_i),
      .valid_q1_i (step_q1.valid),
      .layer2_q1_i(step_q1.layer2),
      .x_q1_i     (x_q1),
      .w1_q1_i    (w1_q1[l*W1Width+:W1Width]),
      .w2_q1_i    (w2_q1[l*W2Width+:W2Width]),
      .h_q1_i     (h_q1[l*ActOutWidth+:ActOutWidth]),
      .valid_q2_i (step_q2.valid),
      .layer2_q2_i(step_q2.layer2),
      .first_q2_i (step_q2.first),
      .bias_i     (chain_q[l]),
      .bias2_i    (l == 0 ? b2_start : '0),
      .act_valid_i(step_q3.valid && !step_q3.layer2 && step_q3.last),
      .act_grp_i  (step_q3.grp),
      .h_we_o     (h_we[l]),
      .h_addr_o   (h_waddr[l*GroupWidth+:GroupWidth]),
      .h_data_o   (h_wdata[l*ActOutWidth+:ActOutWidth]),
      .acc2_o     (partial[l*Acc2Width+:Acc2Width]),
      .act_sat_o  (lane_sat[l])
    );
  end : g_lane

  // ---------------------------------------------------------------------------------------------
  // Layer-2 reduction and the output stage
  // ---------------------------------------------------------------------------------------------
  logic                   tree_valid;
  logic [OutIdxWidth-1:0] tree_out;
  logic [Acc2Width-1:0]   tree_sum;

  carmen_adder_tree #(
    .NumInputs(NumLanes),
    .Width    (Acc2Width),
    .TagWidth (OutIdxWidth)
  ) u_tree (
    .clk_i,
    .rst_ni,
    .valid_i(step_q3.valid && step_q3.layer2 && step_q3.last),
    .tag_i  (step_q3.out),
    .data_i (partial),
    .valid_o(tree_valid),
    .tag_o  (tree_out),
    .sum_o  (tree_sum)
  );

  // b2: NumOutputs words. The first layer-2 step of output m starts lane 0's partial sum from
  // b2[m], so the output stage has no addition before its narrowing.
  (* no_rw_check *) logic [B2Width-1:0] b2_mem [NumOutputs];
  initial begin
    $readmemh(B2Image, b2_mem);
  end
  always_ff @(posedge clk_i) begin
    if (b2_we) begin
      b2_mem[OutIdxWidth'(load_addr)] <= w_data_i[B2Width-1:0];
    end
  end
  // Read (synchronously: block RAM) in stage 1 for the first step of output m in stage 2.
  logic [B2Width-1:0] b2_q2;
  always_ff @(posedge clk_i) begin
    if (step_q1.valid && step_q1.layer2 && step_q1.first) begin
      b2_q2 <= b2_mem[step_q1.out];
    end
  end
  assign b2_start = Acc2Width'(signed'(b2_q2));

  logic                   o1_valid_q, o1_last_q;
  logic [NarrowWidth+1:0] o1_scaled, o1_scaled_q;  // carmen_narrow.svh rescale()
  logic [NarrowWidth:0]   z;                       // {overflow, raw}
  logic                   fifo_push;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      o1_valid_q <= 1'b0;
    end else begin
      o1_valid_q <= tree_valid;
    end
  end

  // Only for a valid sum: the simulation does not narrow every cycle.
  always_comb begin
    o1_scaled = '0;
    if (tree_valid) begin
      o1_scaled = rescale(NarrowWidth'(signed'(tree_sum)), Acc2Frac, OutFrac, 3'(OutQuant));
    end
  end

  always_ff @(posedge clk_i) begin
    if (tree_valid) begin
      o1_scaled_q <= o1_scaled;
      o1_last_q   <= 32'(tree_out) == NumOutputs - 1;
    end
  end

  always_comb begin
    z = '0;
    if (o1_valid_q) begin
      z = saturate_rescaled(o1_scaled_q, OutWidth, OutSigned, 2'(OutOverflow));
    end
  end
  assign fifo_push = o1_valid_q;

  logic [OutWidth:0]            fifo_rdata;
  logic [CreditWidth-1:0]       fifo_count;

  carmen_fifo #(
    .Width(OutWidth + 1),
    .Depth(NumOutputs)
  ) u_out_fifo (
    .clk_i,
    .rst_ni,
    .push_i  (fifo_push),
    .wdata_i ({o1_last_q, z[OutWidth-1:0]}),
    .rvalid_o(m_valid_o),
    .rready_i(m_ready_i),
    .rdata_o (fifo_rdata),
    .count_o (fifo_count)
  );

  assign pop      = m_valid_o && m_ready_i;
  assign m_data_o = fifo_rdata[OutWidth-1:0];
  assign m_last_o = fifo_rdata[OutWidth];

  // ---------------------------------------------------------------------------------------------
  // Weight-load sequencer: a pointer (segment, lane, word) through the images
  // ---------------------------------------------------------------------------------------------
  typedef enum logic [2:0] {
    SegW1      = 3'd0,
    SegB1      = 3'd1,
    SegSigmoid = 3'd2,
    SegW2      = 3'd3,
    SegB2      = 3'd4
  } segment_e;

  segment_e                 seg_q, seg_d;
  logic [LaneIdxWidth-1:0]  seg_lane_q, seg_lane_d;
  logic [LoadAddrWidth-1:0] seg_addr_q, seg_addr_d;
  // seg_last_q: the word at seg_addr_q is its segment's last, kept in a register so that the
  // accept -> load_done -> bias-chain path holds no comparison (the UP5K's critical path).
  logic                     seg_last_q, seg_last_d;
  logic                     lane_last, final_word;
  logic [QuietWidth-1:0]    quiet_q, quiet_d;

  function automatic int unsigned segment_depth(segment_e seg);
    unique case (seg)
      SegW1:      segment_depth = NumGroups * NumInputs;
      SegB1:      segment_depth = NumHidden;
      SegSigmoid: segment_depth = Entries;
      SegW2:      segment_depth = NumGroups * NumOutputs;
      default:    segment_depth = NumOutputs;  // SegB2
    endcase
  endfunction

  // Whether addr is word depth - back of segment seg: in each case a comparison with a constant,
  // so that synthesis builds equality tests and a mux, not a subtractor and a comparator.
  function automatic logic word_from_end(segment_e seg, logic [LoadAddrWidth-1:0] addr,
                                         int unsigned back);
    unique case (seg)
      SegW1:      word_from_end = 32'(addr) == NumGroups * NumInputs - back;
      SegB1:      word_from_end = 32'(addr) == NumHidden - back;
      SegSigmoid: word_from_end = 32'(addr) == Entries - back;
      SegW2:      word_from_end = 32'(addr) == NumGroups * NumOutputs - back;
      default:    word_from_end = 32'(addr) == NumOutputs - back;  // SegB2
    endcase
  endfunction

  always_comb begin
    // Idle: no slope buffered, the sequencer at a frame's start, no step for DrainCycles (every
    // result written), the bias chain loaded.
    core_idle     = fill_q[0] == '0 && fill_q[1] == '0 && phase_q == PhaseLayer1 &&
                    grp_q == '0 && in_q == '0 && 32'(quiet_q) == DrainCycles && !ld_req &&
                    !ld_shift_q;
    w_ready_o     = init_done_q && (loading_q || core_idle);
    lane_last     = 32'(seg_lane_q) == NumLanes - 1;
    final_word    = seg_q == SegB2 && seg_last_q;
    load_addr     = seg_addr_q;
    quiet_d       = issue1 || issue2 ? '0 :
                    (32'(quiet_q) == DrainCycles ? quiet_q : quiet_q + 1'b1);
    // While the port is open (only then can a word be accepted; no step reads): the pointer past
    // the word offered, and the weight bank it goes into. Don't-cares otherwise, left constant
    // so that the simulation does not step the pointer every cycle.
    seg_d         = seg_q;
    seg_lane_d    = seg_lane_q;
    seg_addr_d    = seg_addr_q;
    seg_last_d    = seg_last_q;
    w1_sel        = '0;
    w2_sel        = '0;
    if (w_ready_o) begin
      seg_addr_d = seg_last_q ? '0 : seg_addr_q + 1'b1;
      if (seg_last_q) begin
        unique case (seg_q)
          SegW1: begin
            seg_lane_d = lane_last ? '0 : seg_lane_q + 1'b1;
            seg_d      = lane_last ? SegB1 : SegW1;
          end
          SegB1:      seg_d = HasTable ? SegSigmoid : SegW2;
          SegSigmoid: seg_d = SegW2;
          SegW2: begin
            seg_lane_d = lane_last ? '0 : seg_lane_q + 1'b1;
            seg_d      = lane_last ? SegB2 : SegW2;
          end
          default:    seg_d = SegW1;  // SegB2: done
        endcase
      end
      seg_last_d = seg_last_q ? segment_depth(seg_d) == 1 : word_from_end(seg_q, seg_addr_q, 2);
      w1_sel[seg_lane_q] = seg_q == SegW1;
      w2_sel[seg_lane_q] = seg_q == SegW2;
    end
  end

  assign load_accept = w_valid_i && w_ready_o;
  assign load_done   = load_accept && final_word;
  assign b1_we       = load_accept && seg_q == SegB1;
  assign b2_we       = load_accept && seg_q == SegB2;
  assign table_we    = load_accept && seg_q == SegSigmoid;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      seg_q          <= SegW1;
      seg_lane_q     <= '0;
      seg_addr_q     <= '0;
      seg_last_q     <= segment_depth(SegW1) == 1;
      loading_q      <= 1'b0;
      load_pending_q <= 1'b0;
      quiet_q        <= QuietWidth'(DrainCycles);
    end else begin
      if (load_accept) begin
        seg_q      <= seg_d;
        seg_lane_q <= seg_lane_d;
        seg_addr_q <= seg_addr_d;
        seg_last_q <= seg_last_d;
      end
      loading_q      <= load_accept ? !final_word : loading_q;
      load_pending_q <= w_valid_i && !load_done;
      quiet_q        <= quiet_d;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Sticky status
  // ---------------------------------------------------------------------------------------------
  logic act_sat_q, out_sat_q, frame_err_q, load_err_q;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      act_sat_q   <= 1'b0;
      out_sat_q   <= 1'b0;
      frame_err_q <= 1'b0;
      load_err_q  <= 1'b0;
    end else begin
      load_err_q  <= load_err_q || (load_accept && w_last_i != final_word);
      act_sat_q   <= act_sat_q || (|lane_sat);
      out_sat_q   <= out_sat_q || (o1_valid_q && z[NarrowWidth]);
      frame_err_q <= frame_err_q ||
                     (accept && s_last_i != wr_last);
    end
  end

  assign act_sat_o   = act_sat_q;
  assign out_sat_o   = out_sat_q;
  assign frame_err_o = frame_err_q;
  assign load_err_o  = load_err_q;

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
  // Unused by design: the narrowing result's bits above the output word, the stage-3 `first`
  // flag (only stages 1-2 need it), and a b2 word's bits above acc2 (when the bias is wider).
  logic unused_bits;
  assign unused_bits = ^{z[NarrowWidth:OutWidth], step_q3.first, b2_q2};

`ifndef SYNTHESIS
  initial begin
    // The output stage is OutDepth = 2 registers deep by construction: o1_scaled_q, the FIFO.
    if (carmen_pkg::OutDepth != 2)
      $fatal(1, "carmen_core: carmen_pkg::OutDepth must match the output stage");
    if (NumLanes < 1 || NumLanes > NumHidden)
      $fatal(1, "carmen_core: NumLanes %0d must be in [1, NumHidden = %0d]", NumLanes, NumHidden);
    if (NumInputs < 1 || NumOutputs < 1 || NumLanes > NumInputs)
      $fatal(1, "carmen_core: the bias chain loads within a group: NumLanes <= NumInputs");
    if (Acc1Frac != InFrac + W1Frac - int'(Acc1Drop))
      $fatal(1, "carmen_core: acc1 fraction %0d != input %0d + w1 %0d - drop %0d", Acc1Frac,
             InFrac, W1Frac, Acc1Drop);
    if (Acc2Frac != ActOutFrac + W2Frac - int'(Acc2Drop))
      $fatal(1, "carmen_core: acc2 fraction %0d != act_out %0d + w2 %0d - drop %0d", Acc2Frac,
             ActOutFrac, W2Frac, Acc2Drop);
    if (B1Frac != Acc1Frac || B2Frac != Acc2Frac)
      $fatal(1, "carmen_core: biases must be at their accumulator's fraction");
    if (Acc1Width > 62 || Acc2Width > 62 || OutWidth > 62 || OutWidth < 1)
      $fatal(1, "carmen_core: widths must be in [1, 62]");
  end

  // AXI4-Stream rules for the sender: once valid, hold valid and the payload until accepted.
  SlopeHeldUntilAccepted: assert property (@(posedge clk_i) disable iff (!rst_ni)
      s_valid_i && !s_ready_o |=> s_valid_i && $stable(s_data_i) && $stable(s_last_i))
    else $error("carmen_core: s_valid_i dropped or s_data_i/s_last_i changed before s_ready_o");
  WordHeldUntilAccepted: assert property (@(posedge clk_i) disable iff (!rst_ni)
      w_valid_i && !w_ready_o |=> w_valid_i && $stable(w_data_i) && $stable(w_last_i))
    else $error("carmen_core: w_valid_i dropped or w_data_i/w_last_i changed before w_ready_o");
  NoSlopeWhileLoading: assert property (@(posedge clk_i) disable iff (!rst_ni)
      !(accept && load_accept))
    else $error("carmen_core: a slope and a weight word accepted at once");
  ZernikeHeldUntilAccepted: assert property (@(posedge clk_i) disable iff (!rst_ni)
      m_valid_o && !m_ready_i |=> m_valid_o && $stable(m_data_o) && $stable(m_last_o))
    else $error("carmen_core: m_valid_o dropped or m_data_o changed before m_ready_i");
  // Internal invariants of the schedule.
  BiasChainLoaded: assert property (@(posedge clk_i) disable iff (!rst_ni)
      consume |-> chain_full_q && !ld_req && !ld_shift_q)
    else $error("carmen_core: a layer-1 group started before its biases were loaded");
  LaterGroupsReadFullBuffer: assert property (@(posedge clk_i) disable iff (!rst_ni)
      issue1 && grp_q != '0 |-> 32'(fill_rd) == NumInputs)
    else $error("carmen_core: group %0d reads a slope buffer not yet filled", grp_q);
  NoWriteIntoReleasedBuffer: assert property (@(posedge clk_i) disable iff (!rst_ni)
      release_buf |-> !(accept && wr_buf_q == rd_buf_q))
    else $error("carmen_core: slope buffer released while being written");
  CreditsAccounted: assert property (@(posedge clk_i) disable iff (!rst_ni)
      32'(credit_q) + 32'(fifo_count) <= NumOutputs)
    else $error("carmen_core: output credits %0d + FIFO %0d exceed %0d", credit_q, fifo_count,
                NumOutputs);
  OneOutputPerCredit: assert property (@(posedge clk_i) disable iff (!rst_ni)
      issue2 && grp_q == '0 |-> credit_q != '0)
    else $error("carmen_core: an output started without a FIFO entry");
  // h: the lanes write in lockstep; h[k] is fresh from its write by this frame's layer 1 until
  // this frame's last layer-2 read of it, so layer 2 never reads a stale word (the bubble B is
  // long enough) and layer 1 of the next frame never overwrites one still to be read (h is
  // single-buffered).
  logic [NumGroups-1:0] h_fresh_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      h_fresh_q <= '0;
    end else begin
      if (issue2 && out_last) h_fresh_q[grp_q] <= 1'b0;
      if (h_we[0]) h_fresh_q[h_waddr[GroupWidth-1:0]] <= 1'b1;
    end
  end
  HWrittenInLockstep: assert property (@(posedge clk_i) disable iff (!rst_ni)
      (h_we == '0 || h_we == '1) &&
      (h_we == '0 || h_waddr == {NumLanes{h_waddr[GroupWidth-1:0]}}))
    else $error("carmen_core: the lanes' activations write h out of lockstep");
  HReadAfterWrite: assert property (@(posedge clk_i) disable iff (!rst_ni)
      issue2 |-> h_fresh_q[grp_q])
    else $error("carmen_core: layer 2 reads h[%0d] before layer 1 wrote it", grp_q);
  HNotOverwrittenUnread: assert property (@(posedge clk_i) disable iff (!rst_ni)
      h_we[0] |-> !h_fresh_q[h_waddr[GroupWidth-1:0]])
    else $error("carmen_core: h[%0d] overwritten before layer 2 read it", h_waddr[GroupWidth-1:0]);
  SegmentLastFlagTracksAddress: assert property (@(posedge clk_i) disable iff (!rst_ni)
      seg_last_q == word_from_end(seg_q, seg_addr_q, 1))
    else $error("carmen_core: seg_last_q disagrees with load word %0d of segment %0d",
                seg_addr_q, seg_q);
`endif

endmodule
