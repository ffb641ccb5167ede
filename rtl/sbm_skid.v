// sbm_skid: AXI4-Stream register slice with a skid register (full throughput, both directions
// registered). s_tready is a flip-flop, so a downstream m_tready reaches only this module's registers
// and never the logic that decides what to send. Latency 1 clock; one beat per clock.
`default_nettype none
module sbm_skid #(
    parameter integer W = 32    // payload bits (tdata, tuser, tlast, ... packed)
) (
    input  wire         clk,
    input  wire         rst,
    input  wire [W-1:0] s_data,
    input  wire         s_valid,
    output reg          s_ready,
    output reg  [W-1:0] m_data,
    output reg          m_valid,
    input  wire         m_ready
);
    reg [W-1:0] skid_data;
    reg         skid_valid;
    // Accepted beats go to the output register when it is free this clock, to the skid register otherwise;
    // s_ready stays high while the skid register is empty.
    wire out_free = !m_valid || m_ready;
    always @(posedge clk) begin
        if (rst) begin
            s_ready <= 1'b0; m_valid <= 1'b0; skid_valid <= 1'b0;
        end else begin
            if (out_free) begin
                m_valid    <= skid_valid || (s_ready && s_valid);
                skid_valid <= 1'b0;
            end else if (s_ready && s_valid) begin
                skid_valid <= 1'b1;
            end
            s_ready <= out_free ? 1'b1 : !(skid_valid || (s_ready && s_valid));
        end
        if (out_free) m_data <= skid_valid ? skid_data : s_data;
        // loaded whenever s_ready (the skid register is then empty, and a beat that goes straight to m_data
        // leaves skid_valid low): its enable is a flip-flop, not m_valid and m_ready through a LUT
        if (s_ready) skid_data <= s_data;
    end
endmodule
`default_nettype wire
