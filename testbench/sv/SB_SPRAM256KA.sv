// SB_SPRAM256KA: a behavioural model of the Lattice iCE40 UltraPlus single-port RAM, for the
// simulation (written from the iCE40 SPRAM usage guide's port description, not from a vendor
// model): 16,384 words of 16 bits, everything on the rising CLOCK edge.
//   CHIPSELECT && !WREN: DATAOUT <= mem[ADDRESS] (a read; otherwise DATAOUT holds)
//   CHIPSELECT &&  WREN: the nibbles n of DATAIN with MASKWREN[n] set go into mem[ADDRESS]
//   STANDBY or SLEEP: no access, DATAOUT holds; SLEEP keeps the contents.
//   POWEROFF low: powered off, DATAOUT is 0 (the device loses the contents; the model keeps
//   them, as carmen_spram never powers the RAM off).
// Contents at power-up are undefined on the device; the model starts with whatever the
// simulator's initial values give, so nothing may rely on them.
module SB_SPRAM256KA (
  input  logic [13:0] ADDRESS,
  input  logic [15:0] DATAIN,
  input  logic [3:0]  MASKWREN,
  input  logic        WREN,
  input  logic        CHIPSELECT,
  input  logic        CLOCK,
  input  logic        STANDBY,
  input  logic        SLEEP,
  input  logic        POWEROFF,
  output logic [15:0] DATAOUT
);

  logic [15:0] mem [16384];

  // The write is blocking: mem is read only here, and never in the cycle it is written, so the
  // simulation writes the word in place (no delayed-write shadow checked every cycle).
  always_ff @(posedge CLOCK) begin
    if (!POWEROFF) begin
      DATAOUT <= '0;
    end else if (CHIPSELECT && !STANDBY && !SLEEP) begin
      if (WREN) begin
        for (int n = 0; n < 4; n++) begin
          /* verilator lint_off BLKSEQ */
          if (MASKWREN[n]) mem[ADDRESS][4*n+:4] = DATAIN[4*n+:4];
          /* verilator lint_on BLKSEQ */
        end
      end else begin
        DATAOUT <= mem[ADDRESS];
      end
    end
  end

endmodule
