// sbm_fifo: synchronous first-word-fall-through FIFO (rd_data is the head while !empty; rd_en pops).
// Writes when full and reads when empty are ignored. count, empty and full are registered: empty and full
// are computed for the next clock from count and this clock's pushes and pops, so a pop decided from
// `empty` does not go through a comparator of count first.
`default_nettype none
module sbm_fifo #(
    parameter integer WIDTH = 16,
    parameter integer DEPTH = 32,       // a power of two, >= 2
    parameter integer AW    = 5         // log2(DEPTH)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             wr_en,
    input  wire [WIDTH-1:0] wr_data,
    input  wire             rd_en,
    output wire [WIDTH-1:0] rd_data,
    output reg              empty,
    output reg              full,
    output reg  [AW:0]      count
);
    reg [WIDTH-1:0] mem [0:DEPTH-1];
    reg [AW-1:0] wp, rp;
    wire do_wr = wr_en && !full;
    wire do_rd = rd_en && !empty;
    // count == 1 and count == DEPTH - 1 from the register alone, beside the push and pop decisions.
    wire one      = (count == {{AW{1'b0}}, 1'b1});
    wire all_but1 = (count == DEPTH[AW:0] - 1'b1);
    assign rd_data = mem[rp];
    integer k;
    initial for (k = 0; k < DEPTH; k = k + 1) mem[k] = {WIDTH{1'b0}};
    always @(posedge clk) begin
        if (do_wr) mem[wp] <= wr_data;
        if (rst) begin
            wp <= 0; rp <= 0; count <= 0; empty <= 1'b1; full <= 1'b0;
        end else begin
            if (do_wr) wp <= wp + 1'b1;
            if (do_rd) rp <= rp + 1'b1;
            count <= count + {{AW{1'b0}}, do_wr} - {{AW{1'b0}}, do_rd};
            if (do_wr != do_rd) begin
                empty <= do_rd && one;
                full  <= do_wr && all_but1;
            end
        end
    end
endmodule
`default_nettype wire
