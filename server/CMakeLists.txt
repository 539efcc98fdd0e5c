# gRPC service layer (filled in by the service work).
