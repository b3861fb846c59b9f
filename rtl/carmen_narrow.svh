// carmen_narrow.svh: the ap_fixed narrowing of docs/datapath.md (quantisation first, then
// overflow) as functions on NarrowWidth-bit signed values. Included inside a module that
// declares `localparam int NarrowWidth` first, so that each module narrows at the width its
// formats need rather than at a generic 64 bits (whose carry chains set the clock on an FPGA).
// The testbench's carmen_narrow_tb includes it at 64 bits and checks it against quant::convert
// for every mode; the core benches check the module widths bit for bit.
//
// Preconditions at a call: |v| < 2^(NarrowWidth - 2), 1 <= w <= NarrowWidth - 2, and a right
// shift to_frac - from_frac of at most NarrowWidth - 2 bits. Mode codes: carmen_pkg::Quant*,
// carmen_pkg::Ovf*. Functions assign their name (Yosys 0.23 has no `return`).

/// v / 2^k in target LSBs, rounded by mode q.
function automatic logic signed [NarrowWidth-1:0] quantise(logic signed [NarrowWidth-1:0] v,
                                                           int unsigned k, logic [2:0] q);
  logic signed [NarrowWidth-1:0] floor_v, rem, half;
  logic                          negative, exact, up;
  floor_v  = v >>> k;              // arithmetic shift: floor for negatives too
  rem      = v - (floor_v <<< k);  // in [0, 2^k)
  half     = k == 0 ? NarrowWidth'(0) : NarrowWidth'(1) <<< (k - 1);
  negative = v[NarrowWidth-1];
  exact    = rem == '0;
  if (k == 0 || q == carmen_pkg::QuantTrn) begin
    up = 1'b0;
  end else if (q == carmen_pkg::QuantTrnZero) begin
    up = negative && !exact;
  end else if (rem != half) begin
    up = rem > half;
  end else begin
    // A tie: exactly halfway between floor_v and floor_v + 1.
    unique case (q)
      carmen_pkg::QuantRnd:       up = 1'b1;
      carmen_pkg::QuantRndZero:   up = negative;
      carmen_pkg::QuantRndInf:    up = !negative;
      carmen_pkg::QuantRndConv:   up = floor_v[0];
      carmen_pkg::QuantRndMinInf: up = 1'b0;
      default:                    up = 1'b0;  // not a rounding mode (the manifest reader refuses it)
    endcase
  end
  quantise = up ? floor_v + 1 : floor_v;
endfunction

/// A value already in target LSBs into a w-bit word by overflow mode o: {overflow, raw}, the
/// raw word sign- or zero-extended. `huge` marks a value whose true magnitude exceeds
/// NarrowWidth bits (a left shift lost bits; v holds its low bits): it overflows every format,
/// towards `huge_negative`.
///
/// The range test looks at the bits above the word only (a signed word holds v when they all
/// equal its sign bit, an unsigned one when they are all 0), and the wrapped value is the low w
/// bits sign- or zero-extended: equality tests and wiring, where comparisons against lo and hi
/// would be carry chains in series with the sigmoid's table address (the UP5K's critical path).
function automatic logic [NarrowWidth:0] saturate(logic signed [NarrowWidth-1:0] v, logic huge,
                                                  logic huge_negative, int unsigned w,
                                                  logic is_signed, logic [1:0] o);
  logic signed [NarrowWidth-1:0] lo, hi, above, wrapped, raw;
  logic                          negative, overflow;
  lo       = is_signed ? -(NarrowWidth'(1) <<< (w - 1)) : NarrowWidth'(0);
  hi       = is_signed ? (NarrowWidth'(1) <<< (w - 1)) - 1 : (NarrowWidth'(1) <<< w) - 1;
  above    = is_signed ? v >>> (w - 1) : v >>> w;
  wrapped  = is_signed ? (v <<< (NarrowWidth - w)) >>> (NarrowWidth - w)
                       : v & ((NarrowWidth'(1) <<< w) - 1);
  negative = huge ? huge_negative : v[NarrowWidth-1];
  overflow = huge || !(above == '0 || (is_signed && above == '1));
  if (!overflow) begin
    raw = v;
  end else begin
    unique case (o)
      carmen_pkg::OvfSat:     raw = negative ? lo : hi;
      carmen_pkg::OvfSatZero: raw = '0;
      carmen_pkg::OvfSatSym:  raw = negative ? (is_signed ? -hi : lo) : hi;
      carmen_pkg::OvfWrap:    raw = wrapped;
      // No default: the four items are every value of the 2-bit code.
    endcase
  end
  saturate = {overflow, raw};
endfunction

/// The first half of narrow(): raw v at fraction from_frac in LSBs of to_frac, rounded by mode q:
/// {v < 0, huge, the value} (huge: a left shift lost bits). Split from saturate() so that a
/// pipeline can register between the two.
function automatic logic [NarrowWidth+1:0] rescale(logic signed [NarrowWidth-1:0] v,
                                                   int from_frac, int to_frac, logic [2:0] q);
  int                            s;
  logic signed [NarrowWidth-1:0] shifted;
  logic                          huge;
  s = to_frac - from_frac;
  if (s >= 0) begin
    shifted = v <<< s;
    huge    = s >= NarrowWidth - 1 ? v != '0 : (shifted >>> s) != v;
  end else begin
    shifted = quantise(v, -s > NarrowWidth - 2 ? NarrowWidth - 2 : -s, q);
    huge    = 1'b0;
  end
  rescale = {v < 0, huge, shifted};
endfunction

/// saturate() of a rescale() result into (w, is_signed, o): {overflow, raw}.
function automatic logic [NarrowWidth:0] saturate_rescaled(logic [NarrowWidth+1:0] r,
                                                           int unsigned w, logic is_signed,
                                                           logic [1:0] o);
  saturate_rescaled = saturate(r[NarrowWidth-1:0], r[NarrowWidth], r[NarrowWidth+1], w,
                               is_signed, o);
endfunction

/// ap_fixed narrowing of raw v at fraction from_frac to (w, to_frac, is_signed, q, o):
/// {overflow, raw}. Fractions may be negative.
function automatic logic [NarrowWidth:0] narrow(logic signed [NarrowWidth-1:0] v, int from_frac,
                                                int unsigned w, int to_frac, logic is_signed,
                                                logic [2:0] q, logic [1:0] o);
  narrow = saturate_rescaled(rescale(v, from_frac, to_frac, q), w, is_signed, o);
endfunction
