// sbm_rowhist: the prefiltered rows of both views BLOCK rows back, for the incremental cost (sbm_cost_inc).
// Each enabled clock brings the newest prefiltered pixel pair of one column (lnew, rnew) and
// returns the pair this column had BLOCK steps of the same address ago (lold, rold): with one step per
// column and row, the row BLOCK rows up, the one that leaves the column's window.
// Storage: one (BLOCK x 2 PW)-bit word per column in a simple dual-port RAM, rows newest-1 .. newest-BLOCK;
// the column is read two steps ahead (the RAM output is registered) and written back one row shifted, so
// rows need >= 3 columns. The addresses reach the RAM slices through AREG register levels (sbm_sdp_ram:
// a copy per group of slices, then per slice; B's row history is 24 block RAMs): waddr is the column of the
// step AREG enabled clocks after this one, raddr the column of the step AREG + 2 after.
// Latency: the old pair is presented with the new one.
// Throughput: one column per enabled clock.
`default_nettype none
module sbm_rowhist #(
    parameter integer MAX_WIDTH = 640,
    parameter integer XW        = 10,
    parameter integer BLOCK     = 9,
    parameter integer PW        = 7,
    parameter integer AREG      = 2
) (
    input  wire          clk,
    input  wire          en,
    input  wire [XW-1:0] raddr,     // column of the step AREG + 2 steps after this one
    input  wire [XW-1:0] waddr,     // column of the step AREG steps after this one
    input  wire [PW-1:0] lnew,
    input  wire [PW-1:0] rnew,
    output wire [PW-1:0] lold,
    output wire [PW-1:0] rold
);
    localparam integer EW = 2 * PW;          // one row: {right, left}
    localparam integer WW = BLOCK * EW;      // rows newest-1 (entry 0) .. newest-BLOCK (entry BLOCK-1)

    wire [WW-1:0] rdata;
    wire [WW-1:0] wdata;
    generate
        if (BLOCK == 1) begin : g_one
            assign wdata = {rnew, lnew};
        end else begin : g_shift
            assign wdata = {rdata[(BLOCK-1)*EW-1:0], rnew, lnew};
        end
    endgenerate

    sbm_sdp_ram #(.WIDTH(WW), .DEPTH(MAX_WIDTH), .AW(XW), .OUTREG(1), .AREG(AREG)) u_rows (
        .clk(clk),
        .we(en), .waddr(waddr), .wdata(wdata),
        .re(en), .raddr(raddr), .rdata(rdata)
    );

    assign {rold, lold} = rdata[(BLOCK-1)*EW +: EW];
endmodule
`default_nettype wire
