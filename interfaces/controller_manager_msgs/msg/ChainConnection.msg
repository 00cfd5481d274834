# A controller whose exported reference interfaces another controller claims.
string name
string[] reference_interfaces
