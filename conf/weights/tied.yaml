# Encoder and decoder share one GRU (official "tied" architecture).
tied: true
