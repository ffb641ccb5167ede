// sbm_lut_delay: a LAT-step delay line advancing on en, in LUT RAM: a ring of RD = min(LAT, 16) words,
// read (asynchronously) and written at one pointer, after LAT - RD flip-flop stages when LAT > 16. On ECP5
// a ring of up to 16 words maps to distributed RAM (TRELLIS_DPR16X4, 16 x 4 bits a cell) instead of LAT
// flip-flops per bit. q equals what sbm_delay #(.LAT(LAT)) would show: the d of LAT enabled clocks ago.
// q is not registered (the reader registers it). The ring holds no reset and starts undefined, like the
// datapath's registers: its first LAT words out are those of the clocks before the first LAT steps.
// Latency: LAT >= 1 enabled clocks; one word per enabled clock.
`default_nettype none
module sbm_lut_delay #(
    parameter integer WIDTH = 1,
    parameter integer LAT   = 1
) (
    input  wire             clk,
    input  wire             en,
    input  wire [WIDTH-1:0] d,
    output wire [WIDTH-1:0] q
);
    localparam integer RD = (LAT > 16) ? 16 : LAT;     // the ring's words
    localparam integer PA = (RD <= 2) ? 1 : $clog2(RD);
    localparam integer RD_M1 = RD - 1;
    localparam [PA-1:0] P_LAST = RD_M1[PA-1:0];
    wire [WIDTH-1:0] rin;
    sbm_delay #(.WIDTH(WIDTH), .LAT(LAT - RD)) u_pre (.clk(clk), .en(en), .d(d), .q(rin));
    reg [WIDTH-1:0] ring [0:RD-1];
    reg [PA-1:0]    p;
    initial p = {PA{1'b0}};
    // the word at p was written RD enabled clocks ago: read it, then write this clock's over it
    (* keep *) always @(posedge clk) if (en) p <= (p == P_LAST) ? {PA{1'b0}} : p + 1'b1;
    always @(posedge clk) if (en) ring[p] <= rin;
    assign q = ring[p];
endmodule
`default_nettype wire
