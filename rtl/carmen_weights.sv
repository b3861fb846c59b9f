// carmen_weights: every lane's weights (docs/datapath.md, "Micro-architecture"), in one of the
// carmen_pkg::WeightRam* arrangements, behind one read contract: a step issued at cycle c
// requests lane l's W1 bank word w1_addr_i (layer 1) or W2 bank word w2_addr_i (layer 2), and
// the words appear at c + 1, in w1_o / w2_o bits [l Width +: Width], holding until the next read.
//   WeightRamBanks           each lane's W1 and W2 banks in two block RAMs (carmen_bank),
//                            initialised from their images
//   WeightRamIce40Spram      each lane in one SB_SPRAM256KA (carmen_spram): W1 word a at a, W2
//                            word a at G n_in + a
//   WeightRamIce40SpramPairs lanes 2p and 2p + 1 in one SPRAM: word a holds W1 word a of lane
//                            2p in bits 7:0 and of lane 2p + 1 in bits 15:8 (W1 at most 8 bits,
//                            each written by its byte's nibble mask), word G n_in + a holds lane
//                            2p's W2 word a; lane 2p + 1's W2 bank is a block RAM, so that both
//                            lanes read a W2 word every layer-2 cycle.
// An SPRAM has no image: the weight-load port fills it after power-up. The load port offers lane
// l's W1 / W2 word load_addr_i with w1_sel_i[l] / w2_sel_i[l] (state: set only while no step
// reads, as the core loads while idle) and writes it with load_we_i (the handshake). The address
// and data paths follow the selection alone, so that only the write enables depend on the
// handshake.
module carmen_weights #(
  parameter int unsigned NumLanes      = 8,
  parameter int unsigned NumInputs     = 216,
  parameter int unsigned NumOutputs    = 27,
  /// G: each lane's layer-1 neurons and layer-2 inputs
  parameter int unsigned NumGroups     = 27,
  parameter int unsigned W1Width       = 12,
  parameter int unsigned W2Width       = 12,
  /// a carmen_pkg::WeightRam* code
  parameter int unsigned WeightRam     = 0,
  /// lane l's banks are <prefix><l>.mem (strings of at most carmen_pkg::PrefixChars characters)
  parameter              W1ImagePrefix = "w1_lane",
  parameter              W2ImagePrefix = "w2_lane",
  /// the weight-load port's word and address widths (the core's)
  parameter int unsigned LoadWidth     = 28,
  parameter int unsigned LoadAddrWidth = 13,
  // Derived (not to be overridden)
  localparam int unsigned W1AddrWidth  = carmen_pkg::index_width(NumGroups * NumInputs),
  localparam int unsigned W2AddrWidth  = carmen_pkg::index_width(NumGroups * NumOutputs)
) (
  input  logic                          clk_i,
  // Weight-load port
  input  logic                          load_we_i,
  input  logic [NumLanes-1:0]           w1_sel_i,
  input  logic [NumLanes-1:0]           w2_sel_i,
  input  logic [LoadAddrWidth-1:0]      load_addr_i,
  input  logic [LoadWidth-1:0]          load_data_i,
  // Reads at issue (cycle c): one layer's word of every lane
  input  logic                          rd1_i,
  input  logic [W1AddrWidth-1:0]        w1_addr_i,
  input  logic                          rd2_i,
  input  logic [W2AddrWidth-1:0]        w2_addr_i,
  // Words at c + 1
  output logic [NumLanes*W1Width-1:0]   w1_o,
  output logic [NumLanes*W2Width-1:0]   w2_o
);

  localparam int unsigned W1Words   = NumGroups * NumInputs;
  localparam int unsigned Words     = NumGroups * (NumInputs + NumOutputs);
  localparam int unsigned AddrWidth = carmen_pkg::index_width(Words);
  localparam bit          Pairs     = WeightRam == carmen_pkg::WeightRamIce40SpramPairs;

  // An SPRAM's address: the load port's word while it offers one (W2 after W1), else the step's.
  // Both are the same for every SPRAM; each picks by its own selection.
  logic [AddrWidth-1:0] load_word_addr, step_addr;
  always_comb begin
    load_word_addr = (|w2_sel_i ? AddrWidth'(W1Words) : '0) + AddrWidth'(load_addr_i);
    step_addr      = rd2_i ? AddrWidth'(W1Words) + AddrWidth'(w2_addr_i) : AddrWidth'(w1_addr_i);
  end

  // The block-RAM banks: both of every lane's (banks), the odd lanes' W2 (SPRAM pairs).
  for (genvar l = 0; l < NumLanes; l++) begin : g_lane
    localparam logic [8*carmen_pkg::NameChars-1:0] W1Image =
        carmen_pkg::image_name((8 * carmen_pkg::PrefixChars)'(W1ImagePrefix), l);
    localparam logic [8*carmen_pkg::NameChars-1:0] W2Image =
        carmen_pkg::image_name((8 * carmen_pkg::PrefixChars)'(W2ImagePrefix), l);
    if (WeightRam == carmen_pkg::WeightRamBanks) begin : g_w1_bank
      carmen_bank #(
        .Width    (W1Width),
        .Depth    (W1Words),
        .ImageFile(W1Image)
      ) u_bank (
        .clk_i,
        .req_i  (rd1_i),
        .addr_i (w1_addr_i),
        .data_o (w1_o[l*W1Width+:W1Width]),
        .we_i   (load_we_i && w1_sel_i[l]),
        .waddr_i(W1AddrWidth'(load_addr_i)),
        .wdata_i(load_data_i[W1Width-1:0])
      );
    end
    if (WeightRam == carmen_pkg::WeightRamBanks || (Pairs && l % 2 == 1)) begin : g_w2_bank
      carmen_bank #(
        .Width    (W2Width),
        .Depth    (NumGroups * NumOutputs),
        .ImageFile(W2Image)
      ) u_bank (
        .clk_i,
        .req_i  (rd2_i),
        .addr_i (w2_addr_i),
        .data_o (w2_o[l*W2Width+:W2Width]),
        .we_i   (load_we_i && w2_sel_i[l]),
        .waddr_i(W2AddrWidth'(load_addr_i)),
        .wdata_i(load_data_i[W2Width-1:0])
      );
    end
  end : g_lane

  // One SPRAM per lane: one word for both layers, which the multiplier takes as W1 or W2 by the
  // step's layer (the high bits are the other layer's when the widths differ).
  if (WeightRam == carmen_pkg::WeightRamIce40Spram) begin : g_spram
    localparam int unsigned RamWidth = carmen_pkg::max2(W1Width, W2Width);
    for (genvar l = 0; l < NumLanes; l++) begin : g_lane
      logic                offered;
      logic [RamWidth-1:0] rdata;
      assign offered = w1_sel_i[l] || w2_sel_i[l];
      carmen_spram #(
        .Width(RamWidth),
        .Depth(Words)
      ) u_weights (
        .clk_i,
        .req_i  (rd1_i || rd2_i),
        .we_i   (load_we_i && offered),
        .mask_i (4'b1111),
        .addr_i (offered ? load_word_addr : step_addr),
        .wdata_i(w2_sel_i[l] ? RamWidth'(load_data_i[W2Width-1:0]) :
                               RamWidth'(load_data_i[W1Width-1:0])),
        .data_o (rdata)
      );
      assign w1_o[l*W1Width+:W1Width] = rdata[W1Width-1:0];
      assign w2_o[l*W2Width+:W2Width] = rdata[W2Width-1:0];
      logic unused_rdata;
      assign unused_rdata = ^rdata;
    end : g_lane
  end

  // One SPRAM per lane pair: the W1 words of both lanes side by side, the even lane's W2.
  if (Pairs) begin : g_pairs
    for (genvar p = 0; p < NumLanes / 2; p++) begin : g_pair
      logic        offered;
      logic [3:0]  mask;
      logic [15:0] wdata, rdata;
      always_comb begin
        offered = w1_sel_i[2*p] || w1_sel_i[2*p+1] || w2_sel_i[2*p];
        // A W1 word into its byte (two nibble write enables), a W2 word whole.
        mask    = w1_sel_i[2*p+1] ? 4'b1100 : (w1_sel_i[2*p] ? 4'b0011 : 4'b1111);
        wdata   = w2_sel_i[2*p] ? 16'(load_data_i[W2Width-1:0]) :
                                  {2{8'(load_data_i[W1Width-1:0])}};
      end
      carmen_spram #(
        .Width(16),
        .Depth(Words)
      ) u_weights (
        .clk_i,
        .req_i  (rd1_i || rd2_i),
        .we_i   (load_we_i && offered),
        .mask_i (mask),
        .addr_i (offered ? load_word_addr : step_addr),
        .wdata_i(wdata),
        .data_o (rdata)
      );
      // Each lane's byte (W1Width'() only widens under parameters the assertions refuse).
      assign w1_o[2*p*W1Width+:W1Width]     = W1Width'(rdata[7:0]);
      assign w1_o[(2*p+1)*W1Width+:W1Width] = W1Width'(rdata[15:8]);
      assign w2_o[2*p*W2Width+:W2Width]     = rdata[W2Width-1:0];
      logic unused_rdata;
      assign unused_rdata = ^rdata;
    end : g_pair
  end

  // Unused by design: the load word's bits above a bank's width, the load address's above a
  // bank's depth (which ones depends on the formats and the shape), the SPRAM addresses in the
  // block-RAM arrangement.
  logic unused_load;
  assign unused_load = ^{load_data_i, load_addr_i, load_word_addr, step_addr};

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  initial begin
    if (WeightRam != carmen_pkg::WeightRamBanks && WeightRam != carmen_pkg::WeightRamIce40Spram &&
        WeightRam != carmen_pkg::WeightRamIce40SpramPairs)
      $fatal(1, "carmen_weights: WeightRam %0d is not a carmen_pkg::WeightRam* code", WeightRam);
    if (WeightRam == carmen_pkg::WeightRamIce40SpramPairs && (NumLanes % 2 != 0 || W1Width > 8))
      $fatal(1, "carmen_weights: SPRAM pairs need an even lane count (%0d) and W1 of at most 8 bits (%0d)",
             NumLanes, W1Width);
    if ($bits(W1ImagePrefix) > 8 * carmen_pkg::PrefixChars ||
        $bits(W2ImagePrefix) > 8 * carmen_pkg::PrefixChars)
      $fatal(1, "carmen_weights: image prefixes are limited to %0d characters",
             carmen_pkg::PrefixChars);
  end
  OneLayerPerStep: assert property (@(posedge clk_i) !(rd1_i && rd2_i))
    else $error("carmen_weights: a step of both layers at once");
  NoWordOfferedDuringRead: assert property (@(posedge clk_i)
      !((rd1_i || rd2_i) && (|{w1_sel_i, w2_sel_i})))
    else $error("carmen_weights: a weight word offered while a step reads");
  OneWordAtATime: assert property (@(posedge clk_i) $onehot0({w1_sel_i, w2_sel_i}))
    else $error("carmen_weights: two weight words offered at once");
`endif

endmodule
