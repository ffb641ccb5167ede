// sbm_delay: LAT-stage shift register advancing on en (LAT = 0: a wire). Aligns side-band data with a
// pipelined datapath that stalls on the same enable. en may be NEN copies of one enable, for a long line
// spread over the die: stage k takes en[k * NEN / LAT], so each copy clocks about LAT / NEN stages.
`default_nettype none
module sbm_delay #(
    parameter integer WIDTH = 1,
    parameter integer LAT   = 1,
    parameter integer NEN   = 1    // copies of the enable, 1 .. max(1, LAT)
) (
    input  wire             clk,
    input  wire [NEN-1:0]   en,
    input  wire [WIDTH-1:0] d,
    output wire [WIDTH-1:0] q
);
    generate
        if (LAT == 0) begin : g_wire
            assign q = d;
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_en = ^en ^ clk;
            /* verilator lint_on UNUSEDSIGNAL */
        end else begin : g_regs
            reg [WIDTH-1:0] r [0:LAT-1];
            integer k;
            always @(posedge clk) begin
                if (en[0]) r[0] <= d;
                for (k = 1; k < LAT; k = k + 1)
                    if (en[k * NEN / LAT]) r[k] <= r[k-1];
            end
            assign q = r[LAT-1];
        end
    endgenerate
endmodule
`default_nettype wire
