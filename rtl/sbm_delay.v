// sbm_delay: LAT-stage shift register advancing on en (LAT = 0: a wire). Aligns side-band data with a
// pipelined datapath that stalls on the same enable.
`default_nettype none
module sbm_delay #(
    parameter integer WIDTH = 1,
    parameter integer LAT   = 1
) (
    input  wire             clk,
    input  wire             en,
    input  wire [WIDTH-1:0] d,
    output wire [WIDTH-1:0] q
);
    generate
        if (LAT == 0) begin : g_wire
            assign q = d;
        end else begin : g_regs
            reg [WIDTH-1:0] r [0:LAT-1];
            integer k;
            always @(posedge clk) begin
                if (en) begin
                    r[0] <= d;
                    for (k = 1; k < LAT; k = k + 1) r[k] <= r[k-1];
                end
            end
            assign q = r[LAT-1];
        end
    endgenerate
endmodule
`default_nettype wire
