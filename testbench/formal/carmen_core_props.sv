// carmen_core_props: the formal harness of carmen_core's streaming handshake and buffering
// (docs/reliability.md, "Formal proof of the streaming handshake"), proved by bounded model
// checking with yosys-smtbmc (scripts/formal.py). Written in what Yosys 0.23 reads with
// `read_verilog -formal`: immediate assert / assume / cover in always blocks, $initstate and
// anyconst; no concurrent assertions (the RTL's own, for Verilator, are not read).
//
// u_core is the core under test (carmen_core's parameters chparam'd from the `.vc` of `carmen
// quantize`, so that neither this file nor the script types a format or a size), in any
// environment that keeps to the assumptions: a reset first and at any time after, any slope
// stream and weight-load stream that keeps the AXI4-Stream rules (valid and payload held until
// taken), any back-pressure on the Zernikes. Ghost counters count slopes, frames and Zernikes
// at the ports. Two groups of properties, one per proof (Check, set by the script):
//   CheckStream     the Zernike stream: counts (no duplication), a Zernike of every pending frame
//                   within the cycle model's latency (no loss), `last`, stability while stalled,
//                   reset, the frame-error flag, exact cycle-model timing at full rate; covers;
//   CheckReference  a second core, u_ref, reset once and given one frame of any slopes as fast
//                   as it takes them, never stalled, no weight load: what the core computes for
//                   that frame alone. Frame tag_frame (any constant) of u_core is given the same
//                   slopes (assumed); its Zernikes must be u_ref's, word for word (asserted):
//                   frames kept in order, none lost, duplicated or mixed with another, whatever
//                   came before.
module carmen_core_props #(
  /// which properties (CheckStream, CheckReference)
  parameter int unsigned Check          = 0,
  /// CheckReference: cover a comparison of a frame after the first (the script sets it when the
  /// proof is deep enough for the core's second frame to be out)
  parameter bit          CoverLaterFrame = 1'b0,
  /// the network's shape and the port formats (the `.vc`'s values)
  parameter int unsigned NumInputs      = 4,
  parameter int unsigned NumOutputs     = 3,
  parameter int unsigned InWidth        = 4,
  parameter int unsigned OutWidth       = 4,
  parameter int unsigned W1Width        = 4,
  parameter int unsigned W2Width        = 4,
  parameter int unsigned B1Width        = 4,
  parameter int unsigned B2Width        = 4,
  parameter int unsigned ActOutWidth    = 4,
  /// the cycle model (the manifest's schedule, carmen_hls/latency.h)
  parameter int unsigned IntervalCycles = 1,
  parameter int unsigned LatencyCycles  = 1,
  // Derived (not to be overridden)
  localparam int unsigned LoadWidth     =
      carmen_pkg::load_width(W1Width, W2Width, B1Width, B2Width, ActOutWidth),
  localparam int unsigned FifoCountWidth = carmen_pkg::clog2(NumOutputs + 1),
  localparam int unsigned InIdxWidth     = carmen_pkg::index_width(NumInputs),
  localparam int unsigned CheckStream    = 0,
  localparam int unsigned CheckReference = 1
) (
  input  logic                 clk_i,
  // u_core's environment (free inputs: the solver chooses them every cycle)
  input  logic                 rst_ni,
  input  logic                 s_valid_i,
  input  logic [InWidth-1:0]   s_data_i,
  input  logic                 s_last_i,
  input  logic                 m_ready_i,
  input  logic                 w_valid_i,
  input  logic [LoadWidth-1:0] w_data_i,
  input  logic                 w_last_i,
  // u_ref's slopes (CheckReference)
  input  logic [InWidth-1:0]   ref_data_i
);

  /// Ghost counters: wide enough for the 1000 cycles the script runs at most.
  localparam int unsigned CountWidth = 10;

  // ---------------------------------------------------------------------------------------------
  // The core under test
  // ---------------------------------------------------------------------------------------------
  logic                s_ready, m_valid, m_last, w_ready;
  /// the weight-load port's valid: the environment's (CheckStream), tied low (CheckReference:
  /// its frames are compared with u_ref, which has the weights of the images)
  logic                core_w_valid;
  assign core_w_valid = Check == CheckStream && w_valid_i;
  logic [OutWidth-1:0] m_data;
  logic                act_sat, out_sat, frame_err, load_err;

  carmen_core u_core (
    .clk_i,
    .rst_ni,
    .s_valid_i,
    .s_ready_o  (s_ready),
    .s_data_i,
    .s_last_i,
    .m_valid_o  (m_valid),
    .m_ready_i,
    .m_data_o   (m_data),
    .m_last_o   (m_last),
    .w_valid_i  (core_w_valid),
    .w_ready_o  (w_ready),
    .w_data_i,
    .w_last_i,
    .act_sat_o  (act_sat),
    .out_sat_o  (out_sat),
    .frame_err_o(frame_err),
    .load_err_o (load_err)
  );

  // Probes of u_core's internals: the script connects each probe_<name> to u_core.<name>
  // (`__` for a `.`) after flattening (Yosys 0.23 has no hierarchical references or bind).
  /// output FIFO fill (a cover)
  logic [FifoCountWidth-1:0] probe_fifo_count;
  /// a layer-1 step issued, the input it reads; its slope in the next cycle; layer 1 done with a
  /// frame's slopes (the slope-buffer scoreboard)
  logic                      probe_issue1, probe_release_buf;
  logic [InIdxWidth-1:0]     probe_in_q;
  logic [InWidth-1:0]        probe_x_q1;
  /// a Zernike written into the output FIFO, and the word {last, data} (the FIFO scoreboard)
  logic                      probe_fifo_push;
  logic [OutWidth:0]         probe_u_out_fifo__wdata_i;

  logic accept, pop, load_accept;
  assign accept      = s_valid_i && s_ready;
  assign pop         = m_valid && m_ready_i;
  assign load_accept = core_w_valid && w_ready;

  // ---------------------------------------------------------------------------------------------
  // Environment: reset first, then AXI4-Stream senders (valid and payload held until accepted)
  // ---------------------------------------------------------------------------------------------
  logic past_valid_q = 1'b0;  // a previous cycle exists
  logic in_reset_q, s_wait_q, s_last_q, w_wait_q, w_last_q;
  logic [InWidth-1:0]   s_data_q;
  logic [LoadWidth-1:0] w_data_q;

  always_ff @(posedge clk_i) begin
    past_valid_q <= 1'b1;
    in_reset_q   <= !rst_ni;
    s_wait_q     <= s_valid_i && !s_ready;
    s_data_q     <= s_data_i;
    s_last_q     <= s_last_i;
    w_wait_q     <= core_w_valid && !w_ready;
    w_data_q     <= w_data_i;
    w_last_q     <= w_last_i;
  end

  /// a transfer offered in the previous cycle and not taken, no reset between
  logic s_held, w_held;
  assign s_held = past_valid_q && !in_reset_q && rst_ni && s_wait_q;
  assign w_held = past_valid_q && !in_reset_q && rst_ni && w_wait_q;

  always_comb begin
    if ($initstate) begin
      reset_first: assume (!rst_ni);
    end
    if (s_held) begin
      slope_held: assume (s_valid_i && s_data_i == s_data_q && s_last_i == s_last_q);
    end
    if (w_held) begin
      word_held: assume (core_w_valid && w_data_i == w_data_q && w_last_i == w_last_q);
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Ghost counters (reset with the core): slopes and frames in, Zernikes and frames out
  // ---------------------------------------------------------------------------------------------
  logic [CountWidth-1:0] in_idx_q, frames_in_q, out_idx_q, frames_out_q;
  logic                  frame_err_q;
  logic                  in_last, out_last;
  assign in_last  = 32'(in_idx_q) == NumInputs - 1;
  assign out_last = 32'(out_idx_q) == NumOutputs - 1;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      in_idx_q     <= '0;
      frames_in_q  <= '0;
      out_idx_q    <= '0;
      frames_out_q <= '0;
      frame_err_q  <= 1'b0;
    end else begin
      if (accept) begin
        in_idx_q    <= in_last ? '0 : in_idx_q + 1'b1;
        frames_in_q <= frames_in_q + CountWidth'(in_last);
        frame_err_q <= frame_err_q || s_last_i != in_last;
      end
      if (pop) begin
        out_idx_q    <= out_last ? '0 : out_idx_q + 1'b1;
        frames_out_q <= frames_out_q + CountWidth'(out_last);
      end
    end
  end

  /// frames whose every slope was accepted and whose every Zernike was not yet taken
  logic pending;
  assign pending = frames_in_q != frames_out_q;

  if (Check == CheckStream) begin : g_stream
    // -------------------------------------------------------------------------------------------
    // Counts, last, reset and the protocol of the Zernike stream
    // -------------------------------------------------------------------------------------------
    // No loss: while a frame is pending, a Zernike is taken within the cycle model's latency of
    // cycles in which the receiver is ready (the cycles it stalls are not counted).
    logic [CountWidth-1:0] wait_q;
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        wait_q <= '0;
      end else if (!pending || pop) begin
        wait_q <= '0;
      end else if (m_ready_i) begin
        wait_q <= wait_q + 1'b1;
      end
    end

    always_comb begin
      if (!rst_ni) begin
        // In reset: nothing valid, nothing ready, no status.
        reset_quiet: assert (!m_valid && !s_ready && !w_ready);
        reset_status: assert (!act_sat && !out_sat && !frame_err && !load_err);
      end else begin
        // No duplication: never more frames out than in, a Zernike only of a pending frame.
        frames_out_le_in: assert (frames_out_q <= frames_in_q);
        if (m_valid) begin
          zernike_of_pending_frame: assert (pending);
          // `last` on exactly the NumOutputs-th Zernike of every frame.
          last_on_nth_zernike: assert (m_last == out_last);
        end
        // No loss (above).
        no_frame_starved: assert (32'(wait_q) <= LatencyCycles);
        // The core frames by count and flags a last flag off it.
        frame_error_flag: assert (frame_err == frame_err_q);
      end
    end

    // Zernike held until taken: valid, data and last stable while stalled.
    logic                m_wait_q, m_last_q;
    logic [OutWidth-1:0] m_data_q;
    always_ff @(posedge clk_i) begin
      m_wait_q <= m_valid && !m_ready_i;
      m_data_q <= m_data;
      m_last_q <= m_last;
    end
    always_comb begin
      if (past_valid_q && !in_reset_q && rst_ni && m_wait_q) begin
        zernike_held: assert (m_valid && m_data == m_data_q && m_last == m_last_q);
      end
    end

    // -------------------------------------------------------------------------------------------
    // Scoreboards of the two buffers: slope tag_index of frame tag_frame, and the tag_push-th
    // Zernike written into the output FIFO (any constants)
    // -------------------------------------------------------------------------------------------
    (* anyconst *) logic [CountWidth-1:0] tag_frame, tag_push;
    (* anyconst *) logic [InIdxWidth-1:0] tag_index;
    logic [CountWidth-1:0] layer1_frames_q, pushes_q, pops_q;
    logic                  slope_have_q, word_have_q, read_tagged_q;
    logic [InWidth-1:0]    slope_q;
    logic [OutWidth:0]     word_q;

    always_comb begin
      tag_index_in_frame: assume (32'(tag_index) < NumInputs);
    end

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        layer1_frames_q <= '0;
        pushes_q        <= '0;
        pops_q          <= '0;
        slope_have_q    <= 1'b0;
        word_have_q     <= 1'b0;
        read_tagged_q   <= 1'b0;
      end else begin
        if (accept && frames_in_q == tag_frame && in_idx_q == CountWidth'(tag_index)) begin
          slope_q      <= s_data_i;
          slope_have_q <= 1'b1;
        end
        if (probe_fifo_push && pushes_q == tag_push) begin
          word_q      <= probe_u_out_fifo__wdata_i;
          word_have_q <= 1'b1;
        end
        layer1_frames_q <= layer1_frames_q + CountWidth'(probe_release_buf);
        pushes_q        <= pushes_q + CountWidth'(probe_fifo_push);
        pops_q          <= pops_q + CountWidth'(pop);
        read_tagged_q   <= probe_issue1 && layer1_frames_q == tag_frame && probe_in_q == tag_index;
      end
    end

    always_comb begin
      if (rst_ni) begin
        // Every layer-1 step of the tagged frame that reads the tagged input (one per group)
        // reads that slope as it was taken, and only after it was.
        if (read_tagged_q) begin
          slope_read_as_taken: assert (slope_have_q && probe_x_q1 == slope_q);
        end
        // Layer 1 finishes no frame before its slopes are in.
        layer1_after_input: assert (layer1_frames_q <= frames_in_q);
        // The FIFO gives the tagged word, with its last flag, as the tag_push-th Zernike.
        if (pop && pops_q == tag_push) begin
          fifo_word_kept: assert (word_have_q && {m_last, m_data} == word_q);
        end
      end
    end

    // -------------------------------------------------------------------------------------------
    // The cycle model: slopes offered every cycle from the first one accepted, the Zernikes
    // never stalled and no weight load since reset: the last Zernike of frame k is valid exactly
    // at LatencyCycles + k IntervalCycles after the first slope was accepted (cycle 0).
    // -------------------------------------------------------------------------------------------
    // cycle_q: cycles since the first slope, up to LatencyCycles; then phase_q counts the
    // interval.
    logic                  started_q, full_rate_q;
    logic [CountWidth-1:0] cycle_q, phase_q;
    logic                  model_last;
    assign model_last = started_q && 32'(cycle_q) == LatencyCycles && phase_q == '0;

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        started_q   <= 1'b0;
        full_rate_q <= 1'b1;
        cycle_q     <= '0;
        phase_q     <= '0;
      end else begin
        started_q   <= started_q || accept;
        full_rate_q <= full_rate_q && m_ready_i && !core_w_valid && (s_valid_i || !started_q);
        if (started_q || accept) begin
          if (32'(cycle_q) < LatencyCycles) cycle_q <= cycle_q + 1'b1;
          else phase_q <= 32'(phase_q) == IntervalCycles - 1 ? '0 : phase_q + 1'b1;
        end
      end
    end

    always_comb begin
      if (rst_ni && full_rate_q) begin
        cycle_model_last: assert ((m_valid && m_last) == model_last);
      end
    end

    // -------------------------------------------------------------------------------------------
    // Covers: the interesting states are reachable under the assumptions
    // -------------------------------------------------------------------------------------------
    // A slope taken after a weight load (none is taken while one goes in: the load completed).
    logic load_seen_q, slope_after_load_q;
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        load_seen_q        <= 1'b0;
        slope_after_load_q <= 1'b0;
      end else begin
        load_seen_q        <= load_seen_q || load_accept;
        slope_after_load_q <= !load_accept && (slope_after_load_q || (load_seen_q && accept));
      end
    end

    always_comb begin
      if (rst_ni) begin
        cover_zernike_stalled: cover (m_valid && !m_ready_i);
        cover_fifo_full: cover (32'(probe_fifo_count) == NumOutputs);
        cover_two_frames_in_flight: cover (32'(frames_in_q - frames_out_q) >= 2);
        cover_input_backpressured: cover (s_valid_i && !s_ready && m_valid && !m_ready_i);
        cover_slope_after_load: cover (slope_after_load_q);
        cover_two_frames_at_full_rate: cover (full_rate_q && frames_out_q == 2);
      end
    end
  end : g_stream

  if (Check == CheckReference) begin : g_reference
    // -------------------------------------------------------------------------------------------
    // The reference core and the tagged frame: order kept, nothing lost, duplicated or mixed
    // -------------------------------------------------------------------------------------------
    logic                ref_valid, ref_ready, ref_m_valid, ref_m_last, ref_w_ready;
    logic [OutWidth-1:0] ref_m_data;
    logic [3:0]          ref_status;
    logic                ref_rst_n;
    logic [CountWidth-1:0] ref_in_q, ref_out_q;
    assign ref_rst_n = !$initstate;
    assign ref_valid = 32'(ref_in_q) < NumInputs;  // its frame's slopes as fast as it takes them

    carmen_core u_ref (
      .clk_i,
      .rst_ni     (ref_rst_n),
      .s_valid_i  (ref_valid),
      .s_ready_o  (ref_ready),
      .s_data_i   (ref_data_i),
      .s_last_i   (32'(ref_in_q) == NumInputs - 1),
      .m_valid_o  (ref_m_valid),
      .m_ready_i  (1'b1),
      .m_data_o   (ref_m_data),
      .m_last_o   (ref_m_last),
      .w_valid_i  (1'b0),
      .w_ready_o  (ref_w_ready),
      .w_data_i   ('0),
      .w_last_i   (1'b0),
      .act_sat_o  (ref_status[0]),
      .out_sat_o  (ref_status[1]),
      .frame_err_o(ref_status[2]),
      .load_err_o (ref_status[3])
    );

    /// the frame of u_core (counted from its last reset) compared with u_ref's
    (* anyconst *) logic [CountWidth-1:0] tag_frame;

    // slope i in bits [i InWidth +: InWidth], Zernike m in bits [m OutWidth +: OutWidth]
    logic [NumInputs*InWidth-1:0]   core_x_q, ref_x_q;
    logic [NumInputs-1:0]           core_x_have_q, ref_x_have_q;
    logic [NumOutputs*OutWidth-1:0] core_z_q, ref_z_q;
    logic [NumOutputs-1:0]          core_z_have_q, ref_z_have_q;
    logic                           ref_accept;
    assign ref_accept = ref_valid && ref_ready;

    // u_core's tagged frame (forgotten at its reset, as the frame count is)
    logic stalled_q;  // a Zernike of the tagged frame waited for the receiver
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        core_x_have_q <= '0;
        core_z_have_q <= '0;
        stalled_q     <= 1'b0;
      end else begin
        stalled_q <= stalled_q || (m_valid && !m_ready_i && frames_out_q == tag_frame);
        for (int i = 0; i < NumInputs; i++) begin
          if (accept && frames_in_q == tag_frame && 32'(in_idx_q) == i) begin
            core_x_q[i*InWidth+:InWidth] <= s_data_i;
            core_x_have_q[i]             <= 1'b1;
          end
        end
        for (int m = 0; m < NumOutputs; m++) begin
          if (pop && frames_out_q == tag_frame && 32'(out_idx_q) == m) begin
            core_z_q[m*OutWidth+:OutWidth] <= m_data;
            core_z_have_q[m]               <= 1'b1;
          end
        end
      end
    end

    // u_ref's frame: its first NumInputs slopes and NumOutputs Zernikes
    always_ff @(posedge clk_i or negedge ref_rst_n) begin
      if (!ref_rst_n) begin
        ref_in_q     <= '0;
        ref_out_q    <= '0;
        ref_x_have_q <= '0;
        ref_z_have_q <= '0;
      end else begin
        for (int i = 0; i < NumInputs; i++) begin
          if (ref_accept && 32'(ref_in_q) == i) begin
            ref_x_q[i*InWidth+:InWidth] <= ref_data_i;
            ref_x_have_q[i]             <= 1'b1;
          end
        end
        for (int m = 0; m < NumOutputs; m++) begin
          if (ref_m_valid && 32'(ref_out_q) == m) begin
            ref_z_q[m*OutWidth+:OutWidth] <= ref_m_data;
            ref_z_have_q[m]               <= 1'b1;
          end
        end
        ref_in_q  <= ref_in_q + CountWidth'(ref_accept);
        ref_out_q <= ref_out_q + CountWidth'(ref_m_valid);
      end
    end

    // The tagged frame has u_ref's slopes; its Zernikes are u_ref's, word for word (compared as
    // soon as both are taken).
    logic slopes_agree, zernikes_agree;
    always_comb begin
      slopes_agree   = 1'b1;
      zernikes_agree = 1'b1;
      for (int i = 0; i < NumInputs; i++) begin
        if (core_x_have_q[i] && ref_x_have_q[i] &&
            core_x_q[i*InWidth+:InWidth] != ref_x_q[i*InWidth+:InWidth])
          slopes_agree = 1'b0;
      end
      for (int m = 0; m < NumOutputs; m++) begin
        if (core_z_have_q[m] && ref_z_have_q[m] &&
            core_z_q[m*OutWidth+:OutWidth] != ref_z_q[m*OutWidth+:OutWidth])
          zernikes_agree = 1'b0;
      end
      tagged_frame_slopes: assume (slopes_agree);
      tagged_frame_zernikes: assert (zernikes_agree);
    end

    always_comb begin
      // u_ref gives one frame for its one frame.
      if (ref_m_valid) begin
        ref_one_frame_out: assert (32'(ref_out_q) < NumOutputs);
      end
      // The tagged frame compared whole, after its Zernikes were stalled; a later frame than
      // the first.
      cover_frame_compared_after_stall: cover (&core_z_have_q && &ref_z_have_q && stalled_q);
      if (CoverLaterFrame) begin
        cover_later_frame_compared: cover (&core_z_have_q && &ref_z_have_q && tag_frame != 0);
      end
    end
  end : g_reference

endmodule
