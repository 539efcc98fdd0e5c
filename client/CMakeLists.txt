# The railstab CLI (filled in by the service work).
