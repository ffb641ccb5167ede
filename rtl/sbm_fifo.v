// sbm_fifo: synchronous first-word-fall-through FIFO (rd_data is the head while !empty; rd_en pops).
// Writes when full and reads when empty are ignored. count is registered.
`default_nettype none
module sbm_fifo #(
    parameter integer WIDTH = 16,
    parameter integer DEPTH = 32,       // a power of two
    parameter integer AW    = 5         // log2(DEPTH)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             wr_en,
    input  wire [WIDTH-1:0] wr_data,
    input  wire             rd_en,
    output wire [WIDTH-1:0] rd_data,
    output wire             empty,
    output wire             full,
    output reg  [AW:0]      count
);
    reg [WIDTH-1:0] mem [0:DEPTH-1];
    reg [AW-1:0] wp, rp;
    wire do_wr = wr_en && !full;
    wire do_rd = rd_en && !empty;
    assign empty   = (count == 0);
    assign full    = (count == DEPTH[AW:0]);
    assign rd_data = mem[rp];
    integer k;
    initial for (k = 0; k < DEPTH; k = k + 1) mem[k] = {WIDTH{1'b0}};
    always @(posedge clk) begin
        if (do_wr) mem[wp] <= wr_data;
        if (rst) begin
            wp <= 0; rp <= 0; count <= 0;
        end else begin
            if (do_wr) wp <= wp + 1'b1;
            if (do_rd) rp <= rp + 1'b1;
            count <= count + {{AW{1'b0}}, do_wr} - {{AW{1'b0}}, do_rd};
        end
    end
endmodule
`default_nettype wire
