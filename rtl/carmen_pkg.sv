// carmen_pkg: what every module of the CARMEN data path shares (docs/datapath.md): the pipeline
// depths of the cycle model, the ap_fixed quantisation and overflow modes, the sigmoid methods,
// and the narrowing arithmetic (quantise first, then overflow) written once as functions.
//
// Mode codes are those of golden_model/quant (quant::Quant, quant::Overflow,
// quant::SigmoidMethod, in declaration order), so that a manifest's mode names map to the same
// integers in the testbench and here.
package carmen_pkg;

  // ---------------------------------------------------------------------------------------------
  // Pipeline depths, in cycles (hls/include/carmen_hls/latency.h, kRtlDepths, mirrors them).
  // ---------------------------------------------------------------------------------------------
  /// step issued -> its product in the accumulator (weight read, multiply, accumulate)
  localparam int unsigned MacDepth = 3;
  /// accumulator -> h written (capture, narrowing + sigmoid read, symmetry + write)
  localparam int unsigned ActDepth = 3;
  /// reduced sum -> Zernike valid (bias, narrowing into the output FIFO)
  localparam int unsigned OutDepth = 2;

  // ---------------------------------------------------------------------------------------------
  // ap_fixed modes
  // ---------------------------------------------------------------------------------------------
  /// Quantisation (v = the exact value in target LSBs).
  typedef enum logic [2:0] {
    QuantTrn       = 3'd0,  // AP_TRN: floor(v)
    QuantTrnZero   = 3'd1,  // AP_TRN_ZERO: towards zero
    QuantRnd       = 3'd2,  // AP_RND: nearest, ties towards +inf
    QuantRndZero   = 3'd3,  // AP_RND_ZERO: nearest, ties towards zero
    QuantRndInf    = 3'd4,  // AP_RND_INF: nearest, ties away from zero
    QuantRndMinInf = 3'd5,  // AP_RND_MIN_INF: nearest, ties towards -inf
    QuantRndConv   = 3'd6   // AP_RND_CONV: nearest, ties to even
  } quant_e;

  /// Overflow handling of the quantised value.
  typedef enum logic [1:0] {
    OvfWrap    = 2'd0,  // AP_WRAP: keep the low W bits
    OvfSat     = 2'd1,  // AP_SAT: clamp to [min, max]
    OvfSatZero = 2'd2,  // AP_SAT_ZERO: 0 on overflow
    OvfSatSym  = 2'd3   // AP_SAT_SYM: clamp to [-max, max] (signed; AP_SAT for unsigned)
  } overflow_e;

  /// How h = sigmoid(u) is made (docs/datapath.md, "The sigmoid").
  typedef enum logic [1:0] {
    SigmoidTable  = 2'd0,  // N entries at the bin centres, the entry of |u|'s bin
    SigmoidInterp = 2'd1,  // N + 1 entries at the bin edges, linear interpolation (AP_RND)
    SigmoidPlan   = 2'd2   // PLAN: four power-of-two segments, no table
  } sigmoid_e;

  // ---------------------------------------------------------------------------------------------
  // Elaboration helpers
  // ---------------------------------------------------------------------------------------------
  function automatic int unsigned ceil_div(int unsigned a, int unsigned b);
    return (a + b - 1) / b;
  endfunction

  /// The smallest r with 2^r >= n (latency.h's clog2: 0 for n = 1).
  function automatic int unsigned clog2(int unsigned n);
    int unsigned r = 0;
    while ((64'd1 << r) < 64'(n)) r++;
    return r;
  endfunction

  /// Bits of an index into n things, at least 1 (a 1-deep memory still has an address port).
  function automatic int unsigned index_width(int unsigned n);
    return n > 1 ? clog2(n) : 1;
  endfunction

  function automatic int unsigned max2(int unsigned a, int unsigned b);
    return a > b ? a : b;
  endfunction

  /// Nodes at a level of a binary adder tree over n inputs (level 0: the inputs).
  function automatic int unsigned tree_nodes(int unsigned n, int unsigned level);
    return int'((64'(n) + (64'd1 << level) - 64'd1) >> level);
  endfunction

  /// Words of the sigmoid table of a method (a sigmoid_e code): N bin centres, N + 1 bin edges
  /// for interp, none for PLAN (1: memories keep a word).
  function automatic int unsigned sigmoid_entries(int unsigned method, int unsigned size_log2);
    if (method == 32'(SigmoidPlan)) return 1;
    return (1 << size_log2) + (method == 32'(SigmoidInterp) ? 1 : 0);
  endfunction

  // ---------------------------------------------------------------------------------------------
  // Narrowing: raw * 2^-from_frac to a W-bit format with to_frac fraction bits
  // ---------------------------------------------------------------------------------------------
  /// Every value the data path narrows (accumulators of at most 62 bits, the PLAN segment
  /// value, the interpolation) fits in 64 signed bits with room to spare.
  localparam int unsigned WideWidth = 64;
  typedef logic signed [WideWidth-1:0] wide_t;

  /// A narrowed value: its raw word (sign- or zero-extended to 64 bits) and whether the
  /// quantised value did not fit the format (whatever the overflow mode then did about it).
  typedef struct packed {
    logic  overflow;
    wide_t raw;
  } narrowed_t;

  /// v / 2^k in target LSBs, rounded by mode q. Preconditions: 0 <= k <= 62, |v| < 2^62.
  function automatic wide_t quantise(wide_t v, int unsigned k, quant_e q);
    wide_t floor_v, rem, half;
    logic  negative, exact;
    if (k == 0) return v;
    floor_v  = v >>> k;                 // arithmetic shift: floor for negatives too
    rem      = v - (floor_v <<< k);     // in [0, 2^k)
    half     = wide_t'(1) <<< (k - 1);
    negative = v[WideWidth-1];
    exact    = rem == '0;
    if (q == QuantTrn) return floor_v;
    if (q == QuantTrnZero) return (negative && !exact) ? floor_v + 1 : floor_v;
    if (rem > half) return floor_v + 1;
    if (rem < half) return floor_v;
    // A tie: exactly halfway between floor_v and floor_v + 1.
    unique case (q)
      QuantRnd:       return floor_v + 1;
      QuantRndZero:   return negative ? floor_v + 1 : floor_v;
      QuantRndInf:    return negative ? floor_v : floor_v + 1;
      QuantRndMinInf: return floor_v;
      QuantRndConv:   return floor_v[0] ? floor_v + 1 : floor_v;
      default:        return floor_v;
    endcase
  endfunction

  /// A value already in target LSBs into a w-bit word (1 <= w <= 62) by overflow mode o.
  /// `huge` marks a value whose true magnitude exceeds 64 bits (a left shift lost bits; v holds
  /// its low 64 bits): it overflows every format, towards `huge_negative`.
  function automatic narrowed_t saturate(wide_t v, logic huge, logic huge_negative,
                                         int unsigned w, logic is_signed, overflow_e o);
    wide_t     lo, hi, modulus, wrapped;
    logic      negative;
    narrowed_t r;
    modulus = wide_t'(1) <<< w;
    lo      = is_signed ? -(wide_t'(1) <<< (w - 1)) : wide_t'(0);
    hi      = is_signed ? (wide_t'(1) <<< (w - 1)) - 1 : modulus - 1;
    wrapped = v & (modulus - 1);
    if (is_signed && wrapped > hi) wrapped = wrapped - modulus;
    negative   = huge ? huge_negative : v < 0;
    r.overflow = huge || v < lo || v > hi;
    if (!r.overflow) begin
      r.raw = v;
    end else begin
      unique case (o)
        OvfSat:     r.raw = negative ? lo : hi;
        OvfSatZero: r.raw = '0;
        OvfSatSym:  r.raw = negative ? (is_signed ? -hi : lo) : hi;
        default:    r.raw = wrapped;  // OvfWrap
      endcase
    end
    return r;
  endfunction

  /// ap_fixed narrowing of raw v at fraction from_frac to (w, to_frac, is_signed, q, o):
  /// quantisation first, then overflow. Fractions may be negative; |v| < 2^62.
  function automatic narrowed_t narrow(wide_t v, int from_frac, int unsigned w, int to_frac,
                                       logic is_signed, quant_e q, overflow_e o);
    int    s;
    wide_t shifted;
    logic  huge;
    s = to_frac - from_frac;
    if (s >= 0) begin
      shifted = v <<< s;
      huge    = s >= int'(WideWidth) - 1 ? v != '0 : (shifted >>> s) != v;
    end else begin
      shifted = quantise(v, int'(-s) > 62 ? 62 : int'(-s), q);
      huge    = 1'b0;
    end
    return saturate(shifted, huge, v < 0, w, is_signed, o);
  endfunction

endpackage
