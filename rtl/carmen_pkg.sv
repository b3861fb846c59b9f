// carmen_pkg: what every module of the CARMEN data path shares (docs/datapath.md): the pipeline
// depths of the cycle model, the ap_fixed quantisation and overflow modes, the sigmoid methods,
// the weight RAM styles and elaboration helpers. The narrowing arithmetic itself (quantise first,
// then overflow) is in carmen_narrow.svh, at the width each module needs.
//
// Mode codes are those of the data path's contract (golden_model/quant/include/carmen/quant/
// contract.h: each enum value is its code, and the table names the localparam below); the
// generated parameter file carries the codes, and test_contract checks every localparam here
// against the table.
//
// Not imported: modules name its items carmen_pkg::x, because Yosys 0.23 parses no `import`
// (rtl/README.md lists the SystemVerilog both Yosys 0.23 and Verilator 5 read).
package carmen_pkg;

  // ---------------------------------------------------------------------------------------------
  // Pipeline depths, in cycles (hls/include/carmen_hls/latency.h, kRtlDepths, mirrors them).
  // ---------------------------------------------------------------------------------------------
  /// step issued -> its product in the accumulator (weight read, multiply, accumulate)
  localparam int unsigned MacDepth = 3;
  /// accumulator -> h written (rescale, overflow + sigmoid read, symmetry + write)
  localparam int unsigned ActDepth = 3;
  /// reduced sum -> Zernike valid (rescale, overflow into the output FIFO)
  localparam int unsigned OutDepth = 2;

  // ---------------------------------------------------------------------------------------------
  // ap_fixed modes (localparams rather than enums: Yosys 0.23 resolves neither enum items inside
  // package functions nor casts to package types)
  // ---------------------------------------------------------------------------------------------
  /// Quantisation (v = the exact value in target LSBs): a 3-bit code.
  localparam logic [2:0] QuantTrn       = 3'd0;  // AP_TRN: floor(v)
  localparam logic [2:0] QuantTrnZero   = 3'd1;  // AP_TRN_ZERO: towards zero
  localparam logic [2:0] QuantRnd       = 3'd2;  // AP_RND: nearest, ties towards +inf
  localparam logic [2:0] QuantRndZero   = 3'd3;  // AP_RND_ZERO: nearest, ties towards zero
  localparam logic [2:0] QuantRndInf    = 3'd4;  // AP_RND_INF: nearest, ties away from zero
  localparam logic [2:0] QuantRndMinInf = 3'd5;  // AP_RND_MIN_INF: nearest, ties towards -inf
  localparam logic [2:0] QuantRndConv   = 3'd6;  // AP_RND_CONV: nearest, ties to even

  /// Overflow handling of the quantised value: a 2-bit code.
  localparam logic [1:0] OvfWrap    = 2'd0;  // AP_WRAP: keep the low W bits
  localparam logic [1:0] OvfSat     = 2'd1;  // AP_SAT: clamp to [min, max]
  localparam logic [1:0] OvfSatZero = 2'd2;  // AP_SAT_ZERO: 0 on overflow
  localparam logic [1:0] OvfSatSym  = 2'd3;  // AP_SAT_SYM: clamp to [-max, max] (AP_SAT unsigned)

  /// How h = sigmoid(u) is made (docs/datapath.md, "The sigmoid").
  localparam int unsigned SigmoidTable  = 0;  // N entries at the bin centres, |u|'s bin's entry
  localparam int unsigned SigmoidInterp = 1;  // N + 1 entries at the bin edges, linear (AP_RND)
  localparam int unsigned SigmoidPlan   = 2;  // PLAN: four power-of-two segments, no table

  /// Where the lanes keep their weights (carmen_core's WeightRam, carmen_weights).
  /// Two banks (carmen_bank), W1 and W2, initialised from their images: block RAM.
  localparam int unsigned WeightRamBanks      = 0;
  /// One iCE40 UltraPlus SPRAM (carmen_spram), W1 then W2, filled by the weight-load port only.
  localparam int unsigned WeightRamIce40Spram = 1;
  /// One SPRAM per lane pair: both lanes' W1 (at most 8 bits) side by side, then the even
  /// lane's W2; the odd lane's W2 in a bank (carmen_weights).
  localparam int unsigned WeightRamIce40SpramPairs = 2;

  // ---------------------------------------------------------------------------------------------
  // Elaboration helpers (functions assign their name: Yosys 0.23 has no `return`)
  // ---------------------------------------------------------------------------------------------
  function automatic int unsigned ceil_div(int unsigned a, int unsigned b);
    ceil_div = (a + b - 1) / b;
  endfunction

  /// The smallest r with 2^r >= n (latency.h's clog2: 0 for n = 1).
  function automatic int unsigned clog2(int unsigned n);
    clog2 = 0;
    while ((64'd1 << clog2) < 64'(n)) clog2 = clog2 + 1;
  endfunction

  /// Bits of an index into n things, at least 1 (a 1-deep memory still has an address port).
  function automatic int unsigned index_width(int unsigned n);
    index_width = n > 1 ? clog2(n) : 1;
  endfunction

  function automatic int unsigned max2(int unsigned a, int unsigned b);
    max2 = a > b ? a : b;
  endfunction

  /// The weight-load port's word: the widest image word (W1, W2, b1, b2, the sigmoid table).
  function automatic int unsigned load_width(int unsigned w1, int unsigned w2, int unsigned b1,
                                             int unsigned b2, int unsigned act_out);
    load_width = max2(max2(w1, w2), max2(max2(b1, b2), act_out));
  endfunction

  /// max2 of signed values (fraction-bit differences may be negative).
  function automatic int max_int(int a, int b);
    max_int = a > b ? a : b;
  endfunction

  /// Nodes at a level of a binary adder tree over n inputs (level 0: the inputs).
  function automatic int unsigned tree_nodes(int unsigned n, int unsigned level);
    tree_nodes = 32'((64'(n) + (64'd1 << level) - 64'd1) >> level);
  endfunction

  /// Words of the sigmoid table of a method (a Sigmoid* code): N bin centres, N + 1 bin edges
  /// for interp, none for PLAN (1: memories keep a word).
  function automatic int unsigned sigmoid_entries(int unsigned method, int unsigned size_log2);
    if (method == SigmoidPlan) sigmoid_entries = 1;
    else sigmoid_entries = (1 << size_log2) + (method == SigmoidInterp ? 1 : 0);
  endfunction

  /// Image file names are strings held in vectors of this many characters (a string is
  /// right-aligned in its vector; the leading NUL characters are not part of the name).
  localparam int unsigned NameChars = 256;
  /// The longest prefix image_name takes.
  localparam int unsigned PrefixChars = NameChars - 7;

  /// <prefix><n>.mem, n in decimal (0 <= n < 1000): a lane's bank image (`carmen quantize`
  /// writes w1_lane0.mem, ...). A function, not $sformatf, so that Yosys evaluates it.
  function automatic logic [8*NameChars-1:0] image_name(logic [8*PrefixChars-1:0] prefix,
                                                         int unsigned n);
    logic [7:0] d2, d1, d0;  // decimal digits
    d2 = 8'd48 + 8'(n / 100);
    d1 = 8'd48 + 8'((n / 10) % 10);
    d0 = 8'd48 + 8'(n % 10);
    if (n < 10) image_name = {16'd0, prefix, d0, ".mem"};
    else if (n < 100) image_name = {8'd0, prefix, d1, d0, ".mem"};
    else image_name = {prefix, d2, d1, d0, ".mem"};
  endfunction

endpackage
