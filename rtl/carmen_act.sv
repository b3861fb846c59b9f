// carmen_act: one lane's activation unit, layer-1 accumulator -> h (docs/datapath.md, "The
// sigmoid"). Three cycles (carmen_pkg::ActDepth) from the accumulator's final value to h
// written:
//   A  the accumulator rescaled and rounded to act_in's LSBs (the first half of the narrowing);
//   B  the overflow mode to act_in (u, counted when it overflows), |u| -> table address, table
//      read (PLAN: its segment value instead);
//   C  interpolation (interp) or narrowing to act_out (PLAN), the symmetry
//      sigmoid(-u) = 1 - sigmoid(u), and the write into h_l[k].
module carmen_act #(
  /// accumulator bits and fraction bits
  parameter int unsigned Acc1Width      = 27,
  parameter int          Acc1Frac       = 15,
  /// act_in, the sigmoid's input format
  parameter int unsigned ActInWidth     = 11,
  parameter int          ActInFrac      = 7,
  parameter bit          ActInSigned    = 1'b1,
  /// carmen_pkg::Quant* / Ovf* codes
  parameter int unsigned ActInQuant     = 6,
  parameter int unsigned ActInOverflow  = 1,
  /// act_out, the sigmoid's output format (unsigned, at most 1 integer bit)
  parameter int unsigned ActOutWidth    = 7,
  parameter int          ActOutFrac     = 7,
  parameter int unsigned ActOutQuant    = 6,
  parameter int unsigned ActOutOverflow = 1,
  /// a carmen_pkg::Sigmoid* code
  parameter int unsigned SigmoidMethod  = 0,
  /// table bins N = 2^SigmoidSizeLog2 over |u| in [0, 2^SigmoidRangeLog2)
  parameter int unsigned SigmoidSizeLog2  = 8,
  parameter int          SigmoidRangeLog2 = 3,
  /// the table image (N words, or N + 1 for interp; unused by PLAN)
  parameter              SigmoidImage   = "",
  /// groups: h_l has this many words
  parameter int unsigned NumGroups      = 27,
  // Derived (not to be overridden)
  /// table words: N, N + 1 for interp (PLAN: 1, unused)
  localparam int unsigned Entries       = carmen_pkg::sigmoid_entries(SigmoidMethod,
                                                                   SigmoidSizeLog2),
  localparam int unsigned EntryWidth    = carmen_pkg::index_width(Entries)
) (
  input  logic                                          clk_i,
  input  logic                                          rst_ni,
  // Table write port (the weight-load port; unused by PLAN)
  input  logic                                          table_we_i,
  input  logic [EntryWidth-1:0]                         table_waddr_i,
  input  logic [ActOutWidth-1:0]                        table_wdata_i,
  /// acc_i holds group grp_i's final sum
  input  logic                                          valid_i,
  input  logic [Acc1Width-1:0]                          acc_i,
  input  logic [carmen_pkg::index_width(NumGroups)-1:0] grp_i,
  // h_l[k] write port
  output logic                                          h_we_o,
  output logic [carmen_pkg::index_width(NumGroups)-1:0] h_addr_o,
  output logic [ActOutWidth-1:0]                        h_data_o,
  /// u saturated (one pulse per narrowing that overflowed)
  output logic                                          sat_o
);

  localparam int unsigned GroupWidth = carmen_pkg::index_width(NumGroups);
  localparam int unsigned Method     = SigmoidMethod;
  localparam int          SizeLog2   = SigmoidSizeLog2;
  /// act_in bits below one table bin (the precision guarantees >= 0)
  localparam int          BinShift   = ActInFrac + SigmoidRangeLog2 - SizeLog2;
  localparam int unsigned Shift      = BinShift < 0 ? 0 : BinShift;
  localparam int unsigned HalfWidth  = ActOutWidth + 1;
  /// PLAN's segment value |u| 2^3 + 2^(F + 4) (F = ActInFrac) needs this many bits, unsigned
  localparam int          PlanWidth  = carmen_pkg::max_int(ActInWidth + 4, ActInFrac + 6);
  /// The narrowing width (carmen_narrow.svh): act_in from the accumulator, act_out from PLAN's
  /// value, with the two guard bits its preconditions want.
  localparam int          NarrowWidth = 2 + carmen_pkg::max_int(
      carmen_pkg::max_int(Acc1Width, Acc1Frac - ActInFrac),
      carmen_pkg::max_int(PlanWidth + 1, ActInFrac + 5 - ActOutFrac));
  /// The interpolation t0 + ((t1 - t0) f + 2^(s-1)) >> s, signed: a difference of act_out words
  /// times a fraction below 2^Shift
  localparam int unsigned InterpWidth = ActOutWidth + Shift + 3;

`include "carmen_narrow.svh"

  // ---------------------------------------------------------------------------------------------
  // A: rescale and round (only for a valid sum: the simulation does not narrow every cycle)
  // ---------------------------------------------------------------------------------------------
  logic                   valid_qa;
  logic [NarrowWidth+1:0] scaled, scaled_qa;  // carmen_narrow.svh rescale(): {negative, huge, v}
  logic [GroupWidth-1:0]  grp_qa;

  always_comb begin
    scaled = '0;
    if (valid_i) begin
      scaled = rescale(NarrowWidth'(signed'(acc_i)), Acc1Frac, ActInFrac, 3'(ActInQuant));
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      valid_qa <= 1'b0;
    end else begin
      valid_qa <= valid_i;
    end
  end

  always_ff @(posedge clk_i) begin
    if (valid_i) begin
      scaled_qa <= scaled;
      grp_qa    <= grp_i;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // B: overflow to act_in, magnitude, table address
  // ---------------------------------------------------------------------------------------------
  logic [NarrowWidth:0]         u_wide;  // {overflow, raw}
  logic signed [ActInWidth-1:0] u;
  logic                         negative;
  logic [ActInWidth-1:0]        magnitude;
  logic [ActInWidth-1:0]        bin;  // |u| >> Shift, before clamping
  logic [EntryWidth-1:0]        addr0, addr1;
  logic [ActInWidth-1:0]        frac_b;

  // Evaluated only for a valid capture (the values are don't-cares otherwise): keeps the
  // simulation from narrowing every cycle.
  always_comb begin
    u_wide    = '0;
    u         = '0;
    negative  = 1'b0;
    magnitude = '0;
    bin       = '0;
    frac_b    = '0;
    addr0     = '0;
    addr1     = '0;
    if (valid_qa) begin
      u_wide    = saturate_rescaled(scaled_qa, ActInWidth, ActInSigned, 2'(ActInOverflow));
      u         = u_wide[ActInWidth-1:0];
      negative  = ActInSigned && u[ActInWidth-1];
      // |u_min| = 2^(W-1) is representable as a W-bit magnitude.
      magnitude = negative ? ActInWidth'(-u) : ActInWidth'(u);
      bin       = magnitude >> Shift;
      frac_b    = magnitude & ActInWidth'((64'd1 << Shift) - 64'd1);
      if (Method == carmen_pkg::SigmoidTable) begin
        // table[min(|u| >> s, N - 1)]
        addr0 = 64'(bin) >= (64'd1 << SigmoidSizeLog2) ? EntryWidth'((1 << SigmoidSizeLog2) - 1)
                                                     : EntryWidth'(bin);
      end else if (Method == carmen_pkg::SigmoidInterp) begin
        // t[idx] and t[idx + 1]; from idx >= N on, t[N] (read twice, zero fraction)
        if (64'(bin) >= (64'd1 << SigmoidSizeLog2)) begin
          addr0  = EntryWidth'(1 << SigmoidSizeLog2);
          addr1  = EntryWidth'(1 << SigmoidSizeLog2);
          frac_b = '0;
        end else begin
          addr0 = EntryWidth'(bin);
          addr1 = EntryWidth'(bin) + 1'b1;
        end
      end
    end
  end

  assign sat_o = valid_qa && u_wide[NarrowWidth];

  logic                  valid_qb;
  logic [GroupWidth-1:0] grp_qb;
  logic                  negative_qb;
  logic [ActInWidth-1:0] frac_qb;
  logic [ActInWidth-1:0] magnitude_qb;
  logic [ActOutWidth-1:0] t0_qb, t1_qb;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      valid_qb <= 1'b0;
    end else begin
      valid_qb <= valid_qa;
    end
  end

  always_ff @(posedge clk_i) begin
    if (valid_qa) begin
      grp_qb       <= grp_qa;
      negative_qb  <= negative;
      frac_qb      <= frac_b;
      magnitude_qb <= magnitude;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // B: the table (one read port; two for interp, a dual-port ROM)
  // ---------------------------------------------------------------------------------------------
  if (Method == carmen_pkg::SigmoidTable || Method == carmen_pkg::SigmoidInterp) begin : g_table
    carmen_bank #(
      .Width    (ActOutWidth),
      .Depth    (Entries),
      .ImageFile(SigmoidImage)
    ) u_table0 (
      .clk_i,
      .req_i  (valid_qa),
      .addr_i (addr0),
      .data_o (t0_qb),
      .we_i   (table_we_i),
      .waddr_i(table_waddr_i),
      .wdata_i(table_wdata_i)
    );
    if (Method == carmen_pkg::SigmoidInterp) begin : g_second_port
      carmen_bank #(
        .Width    (ActOutWidth),
        .Depth    (Entries),
        .ImageFile(SigmoidImage)
      ) u_table1 (
        .clk_i,
        .req_i  (valid_qa),
        .addr_i (addr1),
        .data_o (t1_qb),
        .we_i   (table_we_i),
        .waddr_i(table_waddr_i),
        .wdata_i(table_wdata_i)
      );
    end else begin : g_one_port
      assign t1_qb = '0;
      logic [EntryWidth-1:0] unused_addr1;
      assign unused_addr1 = addr1;
    end
  end else begin : g_no_table
    assign t0_qb = '0;
    assign t1_qb = '0;
    logic unused_table;
    assign unused_table = ^{addr0, addr1, table_we_i, table_waddr_i, table_wdata_i};
  end

  // ---------------------------------------------------------------------------------------------
  // C: h(|u|), symmetry, write
  // ---------------------------------------------------------------------------------------------
  logic [ActOutWidth-1:0] h_magnitude;
  logic [HalfWidth-1:0]   h_full;  // one bit more: 2^F_h - h must be seen not to overflow
  logic signed [NarrowWidth-1:0] plan_v;
  logic [NarrowWidth:0]          plan_h;  // {overflow, raw}
  logic signed [InterpWidth-1:0] interp_v;

  always_comb begin
    plan_v      = '0;
    plan_h      = '0;
    interp_v    = '0;
    h_magnitude = '0;
    h_full      = '0;
    if (valid_qb) begin
      // PLAN (Amin et al. 1997), exact at fraction ActInFrac + 5: 1 from 5 on; |u|/32 + 27/32
      // from 2.375; |u|/8 + 5/8 from 1; |u|/4 + 1/2 below.
      if (64'(magnitude_qb) >= (64'd5 << ActInFrac)) begin
        plan_v = NarrowWidth'(32) <<< ActInFrac;
      end else if (64'(magnitude_qb) >= ((64'd19 << ActInFrac) >> 3)) begin
        plan_v = NarrowWidth'(magnitude_qb) + (NarrowWidth'(27) <<< ActInFrac);
      end else if (64'(magnitude_qb) >= (64'd1 << ActInFrac)) begin
        plan_v = (NarrowWidth'(magnitude_qb) <<< 2) + (NarrowWidth'(20) <<< ActInFrac);
      end else begin
        plan_v = (NarrowWidth'(magnitude_qb) <<< 3) + (NarrowWidth'(16) <<< ActInFrac);
      end
      plan_h = narrow(plan_v, ActInFrac + 5, ActOutWidth, ActOutFrac, 1'b0, 3'(ActOutQuant),
                      2'(ActOutOverflow));
      // t0 + ((t1 - t0) f + 2^(s-1)) >> s, AP_RND of the interpolated step
      interp_v = $signed(InterpWidth'(t0_qb)) +
                 ((($signed(InterpWidth'(t1_qb)) - $signed(InterpWidth'(t0_qb))) *
                   $signed(InterpWidth'(frac_qb)) +
                   (Shift > 0 ? (InterpWidth'(1) <<< (Shift - 1)) : InterpWidth'(0))) >>> Shift);
      unique case (Method)
        carmen_pkg::SigmoidInterp: h_magnitude = ActOutWidth'(interp_v);
        carmen_pkg::SigmoidPlan:   h_magnitude = plan_h[ActOutWidth-1:0];
        default:                   h_magnitude = t0_qb;
      endcase
      h_full = negative_qb ? (HalfWidth'(1) << ActOutFrac) - HalfWidth'(h_magnitude)
                           : HalfWidth'(h_magnitude);
    end
  end

  // Unused by design: the interpolation's and PLAN's bits above act_out, PLAN's overflow flag
  // (h = 1 saturating to the largest act_out is the contract, not an event worth counting).
  logic unused_bits;
  assign unused_bits = ^{interp_v[InterpWidth-1:ActOutWidth], plan_h[NarrowWidth:ActOutWidth]};

  assign h_we_o   = valid_qb;
  assign h_addr_o = grp_qb;
  assign h_data_o = h_full[ActOutWidth-1:0];

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  initial begin
    if (Method != carmen_pkg::SigmoidTable && Method != carmen_pkg::SigmoidInterp &&
        Method != carmen_pkg::SigmoidPlan)
      $fatal(1, "carmen_act: SigmoidMethod %0d is not a carmen_pkg::Sigmoid* code", SigmoidMethod);
    if (Method != carmen_pkg::SigmoidPlan && BinShift < 0)
      $fatal(1, "carmen_act: act_in has %0d fraction bits, the table's step needs %0d", ActInFrac,
             SizeLog2 - SigmoidRangeLog2);
    if (Method == carmen_pkg::SigmoidPlan && ActInFrac < 3)
      $fatal(1, "carmen_act: PLAN needs act_in with >= 3 fraction bits (its breakpoint 2.375)");
    if (ActOutFrac < int'(ActOutWidth) - 1 || ActOutFrac > int'(ActOutWidth))
      $fatal(1, "carmen_act: act_out must be unsigned with at most 1 integer bit");
    if (Acc1Width > 62 || ActInWidth > 62 || ActInWidth < 2)
      $fatal(1, "carmen_act: widths out of range");
  end
  // 1 - sigmoid(|u|) never goes below 0 (table entries and PLAN stay <= 1).
  HalfNeverNegative: assert property (@(posedge clk_i) disable iff (!rst_ni)
      valid_qb |-> !h_full[HalfWidth-1])
    else $error("carmen_act: 2^F_h - h(|u|) does not fit act_out");
`endif

endmodule
