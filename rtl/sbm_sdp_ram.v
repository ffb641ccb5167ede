// sbm_sdp_ram: simple dual-port RAM, one write port and one registered read port (block-RAM inferable).
// Read: rdata <= mem[raddr] on a clock edge with re = 1 (1 cycle latency); a read and a write of the same
// address in one cycle return the old word. OUTREG = 1 adds an output register, also advancing on re
// (2 cycles latency): a block RAM's clock-to-output (about 4.3 ns on ECP5) then ends at a flip-flop
// instead of in the logic behind it. OUTREG = 2 adds two (3 cycles latency): the first has only the
// second as its load, so it can sit beside the RAM however far the logic behind it is placed.
// Contents start at zero.
`default_nettype none
module sbm_sdp_ram #(
    parameter integer WIDTH = 16,
    parameter integer DEPTH = 640,
    parameter integer AW    = 10,
    parameter integer OUTREG = 0
) (
    input  wire             clk,
    input  wire             we,
    input  wire [AW-1:0]    waddr,
    input  wire [WIDTH-1:0] wdata,
    input  wire             re,
    input  wire [AW-1:0]    raddr,
    output reg  [WIDTH-1:0] rdata
);
    reg [WIDTH-1:0] mem [0:DEPTH-1];
    reg [WIDTH-1:0] q;
    integer k;
    initial begin
        for (k = 0; k < DEPTH; k = k + 1) mem[k] = {WIDTH{1'b0}};
        q = {WIDTH{1'b0}};
    end
    always @(posedge clk) begin
        if (we) mem[waddr] <= wdata;
        if (re) q <= mem[raddr];
    end
    generate
        if (OUTREG >= 2) begin : g_outreg2
            reg [WIDTH-1:0] q1;
            initial begin q1 = {WIDTH{1'b0}}; rdata = {WIDTH{1'b0}}; end
            always @(posedge clk) if (re) begin q1 <= q; rdata <= q1; end
        end else if (OUTREG == 1) begin : g_outreg
            initial rdata = {WIDTH{1'b0}};
            always @(posedge clk) if (re) rdata <= q;
        end else begin : g_direct
            always @* rdata = q;
        end
    endgenerate
endmodule
`default_nettype wire
