"""Forward time-domain simulation of the car-on-track model with driver plug-ins (issue [G])."""
