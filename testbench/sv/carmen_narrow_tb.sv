// carmen_narrow_tb: narrow() of rtl/carmen_narrow.svh, at 64 bits, with every argument a port, so
// that one model checks the RTL's ap_fixed narrowing for every format and mode against
// quant::convert.
module carmen_narrow_tb (
  /// raw value (|v| < 2^62)
  input  logic [63:0] v_i,
  /// its fraction bits (two's complement)
  input  logic [7:0]  from_frac_i,
  /// the target: width (1..62), fraction bits (two's complement), signedness, modes
  input  logic [5:0]  width_i,
  input  logic [7:0]  to_frac_i,
  input  logic        is_signed_i,
  input  logic [2:0]  quant_i,
  input  logic [1:0]  overflow_i,
  /// the narrowed raw word, sign- or zero-extended to 64 bits, and whether it overflowed
  output logic [63:0] raw_o,
  output logic        overflow_o
);

  localparam int NarrowWidth = 64;
`include "carmen_narrow.svh"

  logic [NarrowWidth:0] r;  // {overflow, raw}

  always_comb begin
    r = narrow(signed'(v_i), 32'(signed'(from_frac_i)), 32'(width_i), 32'(signed'(to_frac_i)),
               is_signed_i, quant_i, overflow_i);
  end

  assign raw_o      = r[NarrowWidth-1:0];
  assign overflow_o = r[NarrowWidth];

endmodule
