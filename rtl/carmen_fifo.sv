// carmen_fifo: a synchronous FIFO whose head is a register (no fall-through delay: a word
// pushed at an edge is valid on the read side right after it). The writer reserves space
// itself (the core's output credits), so a push into a full FIFO is an error, not a stall.
module carmen_fifo #(
  /// bits per entry
  parameter int unsigned Width = 8,
  /// entries
  parameter int unsigned Depth = 4
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  // Write side (no ready: the writer never pushes into a full FIFO)
  input  logic             push_i,
  input  logic [Width-1:0] wdata_i,
  // Read side, valid/ready
  output logic             rvalid_o,
  input  logic             rready_i,
  output logic [Width-1:0] rdata_o,
  /// entries held
  output logic [carmen_pkg::clog2(Depth + 1)-1:0] count_o
);

  localparam int unsigned PtrWidth   = carmen_pkg::index_width(Depth);
  localparam int unsigned CountWidth = carmen_pkg::clog2(Depth + 1);

  logic [Width-1:0]      mem_q [Depth];
  logic [PtrWidth-1:0]   wr_ptr_q, rd_ptr_q;
  logic [CountWidth-1:0] count_q;
  logic                  pop;

  assign pop      = rvalid_o && rready_i;
  assign rvalid_o = count_q != '0;
  assign rdata_o  = mem_q[rd_ptr_q];
  assign count_o  = count_q;

  function automatic logic [PtrWidth-1:0] next_ptr(logic [PtrWidth-1:0] p);
    next_ptr = 32'(p) == Depth - 1 ? '0 : p + 1'b1;
  endfunction

  // The read side's handshake (pop) goes straight into the flops: no combinational logic here
  // reads rready_i (carmen_core: state-driven logic is evaluated once a cycle in simulation).
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      wr_ptr_q <= '0;
      rd_ptr_q <= '0;
      count_q  <= '0;
    end else begin
      wr_ptr_q <= push_i ? next_ptr(wr_ptr_q) : wr_ptr_q;
      rd_ptr_q <= pop ? next_ptr(rd_ptr_q) : rd_ptr_q;
      count_q  <= count_q + CountWidth'(push_i) - CountWidth'(pop);
    end
  end

  // Storage: no reset (only words counted by count_q are ever read).
  always_ff @(posedge clk_i) begin
    if (push_i) begin
      mem_q[wr_ptr_q] <= wdata_i;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Assertions
  // ---------------------------------------------------------------------------------------------
`ifndef SYNTHESIS
  initial begin
    if (Depth < 1) $fatal(1, "carmen_fifo: Depth must be >= 1");
  end
  NoPushWhenFull: assert property (@(posedge clk_i) disable iff (!rst_ni)
      push_i |-> (32'(count_q) < Depth || pop))
    else $error("carmen_fifo: push into a full FIFO (%0d entries)", Depth);
  ReadStableWhileStalled: assert property (@(posedge clk_i) disable iff (!rst_ni)
      rvalid_o && !rready_i |=> rvalid_o && $stable(rdata_o))
    else $error("carmen_fifo: head changed while stalled");
`endif

endmodule
