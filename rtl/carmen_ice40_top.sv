// carmen_ice40_top: carmen_core on a Lattice iCE40 UltraPlus UP5K, whose SG48 package has 39
// I/O pins, fewer than the core's streams (65): the slope stream and the weight-load stream
// share one input bus, the weights arriving as bytes. Build it with WeightRam =
// carmen_pkg::WeightRamIce40Spram (scripts/hardware_report.sh does, with 4 lanes).
//
// Input (AXI4-Stream-style slave, 14 pins): in_sel_i picks the destination of each transfer.
//   in_sel_i = 0: a slope (the core's s_* stream), in_data_i[InWidth-1:0], in_last_i on the
//                 frame's last;
//   in_sel_i = 1: a byte of the weight-load stream (the core's w_* stream), in_data_i[7:0];
//                 each load word goes in as LoadBytes bytes, least significant first, and
//                 in_last_i marks the last byte of the last word.
// Output (15 pins): the core's Zernike stream. Status (2 pins, sticky until reset): sat_o (an
// act_in or output saturation), err_o (a last flag off its count, of slopes, load words or
// bytes). The parameters are carmen_core's, passed through unchanged; the defaults are too, but
// for 4 lanes with their weights in SPRAM (each lane's 54 x 243 words fill 13,122 of 16,384).
module carmen_ice40_top #(
  /// carmen_core's parameters, one for one (documented there)
  parameter int unsigned NumLanes         = 4,
  parameter int unsigned NumInputs        = 216,
  parameter int unsigned NumHidden        = 216,
  parameter int unsigned NumOutputs       = 27,
  parameter int unsigned InWidth          = 10,
  parameter int          InFrac           = 7,
  parameter int unsigned W1Width          = 12,
  parameter int          W1Frac           = 8,
  parameter int unsigned B1Width          = 27,
  parameter int          B1Frac           = 15,
  parameter int unsigned Acc1Width        = 27,
  parameter int          Acc1Frac         = 15,
  parameter int unsigned Acc1Drop         = 0,
  parameter int unsigned ActInWidth       = 11,
  parameter int          ActInFrac        = 7,
  parameter bit          ActInSigned      = 1'b1,
  parameter int unsigned ActInQuant       = 6,
  parameter int unsigned ActInOverflow    = 1,
  parameter int unsigned ActOutWidth      = 7,
  parameter int          ActOutFrac       = 7,
  parameter int unsigned ActOutQuant      = 6,
  parameter int unsigned ActOutOverflow   = 1,
  parameter int unsigned W2Width          = 12,
  parameter int          W2Frac           = 2,
  parameter int unsigned B2Width          = 22,
  parameter int          B2Frac           = 7,
  parameter int unsigned Acc2Width        = 22,
  parameter int          Acc2Frac         = 7,
  parameter int unsigned Acc2Drop         = 2,
  parameter int unsigned OutWidth         = 12,
  parameter int          OutFrac          = -2,
  parameter bit          OutSigned        = 1'b1,
  parameter int unsigned OutQuant         = 6,
  parameter int unsigned OutOverflow      = 1,
  parameter int unsigned SigmoidMethod    = 0,
  parameter int unsigned SigmoidSizeLog2  = 8,
  parameter int          SigmoidRangeLog2 = 3,
  parameter int unsigned WeightRam        = carmen_pkg::WeightRamIce40Spram,
  parameter              W1ImagePrefix    = "w1_lane",
  parameter              W2ImagePrefix    = "w2_lane",
  parameter              B1Image          = "b1.mem",
  parameter              B2Image          = "b2.mem",
  parameter              SigmoidImage     = "sigmoid.mem",
  // Derived (not to be overridden)
  /// the core's weight-load word (carmen_core's LoadWidth), and the bytes that carry one
  localparam int unsigned LoadWidth       =
      carmen_pkg::load_width(W1Width, W2Width, B1Width, B2Width, ActOutWidth),
  localparam int unsigned LoadBytes       = carmen_pkg::ceil_div(LoadWidth, 8),
  localparam int unsigned BusWidth        = carmen_pkg::max2(InWidth, 8)
) (
  input  logic                clk_i,
  /// asynchronous, active low
  input  logic                rst_ni,
  // The shared input bus (AXI4-Stream-style slave)
  input  logic                in_valid_i,
  output logic                in_ready_o,
  /// 0: a slope, 1: a weight byte
  input  logic                in_sel_i,
  /// a slope in the low InWidth bits, or a byte in the low 8
  input  logic [BusWidth-1:0] in_data_i,
  /// the frame's last slope, or the load's last byte
  input  logic                in_last_i,
  // Zernikes out (AXI4-Stream-style master): carmen_core's m_* stream
  output logic                out_valid_o,
  input  logic                out_ready_i,
  output logic [OutWidth-1:0] out_data_o,
  output logic                out_last_o,
  // Status, sticky until reset
  /// act_in or an output saturated
  output logic                sat_o,
  /// a last flag off its count: slopes, load words, or a byte that does not end a word
  output logic                err_o
);

  localparam int unsigned ByteIdxWidth = carmen_pkg::index_width(LoadBytes);

  // ---------------------------------------------------------------------------------------------
  // Weight bytes -> load words: bytes shift in from the top; a complete word waits in word_q
  // until the core takes it, and no byte is taken meanwhile.
  // ---------------------------------------------------------------------------------------------
  logic [8*LoadBytes-1:0]  word_q;
  logic [ByteIdxWidth-1:0] byte_q;
  logic                    word_valid_q, word_last_q, byte_err_q;
  logic                    w_ready, byte_accept, word_done;

  assign byte_accept = in_valid_i && in_sel_i && !word_valid_q;
  assign word_done   = byte_accept && 32'(byte_q) == LoadBytes - 1;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      byte_q       <= '0;
      word_valid_q <= 1'b0;
      byte_err_q   <= 1'b0;
    end else begin
      if (byte_accept) begin
        byte_q <= word_done ? '0 : byte_q + 1'b1;
        // in_last_i belongs on a word's last byte.
        byte_err_q <= byte_err_q || (in_last_i && !word_done);
      end
      word_valid_q <= word_done || (word_valid_q && !w_ready);
    end
  end

  always_ff @(posedge clk_i) begin
    if (byte_accept) begin
      word_q <= {in_data_i[7:0], word_q[8*LoadBytes-1:8]};
    end
    if (word_done) begin
      word_last_q <= in_last_i;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // The core
  // ---------------------------------------------------------------------------------------------
  logic s_ready, act_sat, out_sat, frame_err, load_err;

  assign in_ready_o = in_sel_i ? !word_valid_q : s_ready;

  carmen_core #(
    .NumLanes        (NumLanes),
    .NumInputs       (NumInputs),
    .NumHidden       (NumHidden),
    .NumOutputs      (NumOutputs),
    .InWidth         (InWidth),
    .InFrac          (InFrac),
    .W1Width         (W1Width),
    .W1Frac          (W1Frac),
    .B1Width         (B1Width),
    .B1Frac          (B1Frac),
    .Acc1Width       (Acc1Width),
    .Acc1Frac        (Acc1Frac),
    .Acc1Drop        (Acc1Drop),
    .ActInWidth      (ActInWidth),
    .ActInFrac       (ActInFrac),
    .ActInSigned     (ActInSigned),
    .ActInQuant      (ActInQuant),
    .ActInOverflow   (ActInOverflow),
    .ActOutWidth     (ActOutWidth),
    .ActOutFrac      (ActOutFrac),
    .ActOutQuant     (ActOutQuant),
    .ActOutOverflow  (ActOutOverflow),
    .W2Width         (W2Width),
    .W2Frac          (W2Frac),
    .B2Width         (B2Width),
    .B2Frac          (B2Frac),
    .Acc2Width       (Acc2Width),
    .Acc2Frac        (Acc2Frac),
    .Acc2Drop        (Acc2Drop),
    .OutWidth        (OutWidth),
    .OutFrac         (OutFrac),
    .OutSigned       (OutSigned),
    .OutQuant        (OutQuant),
    .OutOverflow     (OutOverflow),
    .SigmoidMethod   (SigmoidMethod),
    .SigmoidSizeLog2 (SigmoidSizeLog2),
    .SigmoidRangeLog2(SigmoidRangeLog2),
    .WeightRam       (WeightRam),
    .W1ImagePrefix   (W1ImagePrefix),
    .W2ImagePrefix   (W2ImagePrefix),
    .B1Image         (B1Image),
    .B2Image         (B2Image),
    .SigmoidImage    (SigmoidImage)
  ) u_core (
    .clk_i,
    .rst_ni,
    .s_valid_i  (in_valid_i && !in_sel_i),
    .s_ready_o  (s_ready),
    .s_data_i   (in_data_i[InWidth-1:0]),
    .s_last_i   (in_last_i),
    .m_valid_o  (out_valid_o),
    .m_ready_i  (out_ready_i),
    .m_data_o   (out_data_o),
    .m_last_o   (out_last_o),
    .w_valid_i  (word_valid_q),
    .w_ready_o  (w_ready),
    .w_data_i   (word_q[LoadWidth-1:0]),
    .w_last_i   (word_last_q),
    .act_sat_o  (act_sat),
    .out_sat_o  (out_sat),
    .frame_err_o(frame_err),
    .load_err_o (load_err)
  );

  assign sat_o = act_sat || out_sat;
  assign err_o = frame_err || load_err || byte_err_q;

  // Unused by design: the bus bits above a byte or a slope, the padding of the last byte.
  logic unused_bits;
  assign unused_bits = ^{in_data_i, word_q};

endmodule
